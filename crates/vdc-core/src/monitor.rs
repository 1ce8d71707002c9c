//! The sensors checked against each other (docs/theory.md §2.6): every joint has two position
//! sensors the geometry ties together, its encoder q and its actuator's stroke x (a vane's
//! angle), with x = x̂(q) through the cylinder triangle (x = l(q) − l_0) or x = q + offset. The
//! monitor compares them on readings only, never the plant's truth:
//!
//! ```text
//! r = (x − x̂(q)) / l′(q)        the disagreement in joint-angle units (l′ = dx̂/dq, 1 for a vane)
//! ```
//!
//! A reading is flagged when
//! - it stops changing (bit for bit, [`MonitorSettings::freeze_ticks`] periods in a row) while its
//!   partner moves by more than [`MonitorSettings::freeze_motion`] (rad), or
//! - |r| exceeds [`MonitorSettings::angle_threshold`] (rad): the reading blamed is the one whose
//!   last periods held the larger jump (the change of its per-period increment).
//!
//! A flagged reading is replaced by its partner's: the encoder by the angle the stroke implies
//! (x̂(q) = x solved by Newton's method from the last angle used), the stroke by x̂(q). The flag
//! clears once the reading changes again and |r| is back within half the threshold: the two
//! readings then agree, so that handing back does not step the controller's input.
//!
//! Each chamber pressure is checked against the flows that move it and the force the dynamics
//! expect. Oil is compressible and the valve's spool moves continuously, so a chamber's pressure
//! rate ṗ = β/V (Q − A ẋ) is continuous: its one-period increment changes by a small fraction of
//! a bar from one period to the next (0.16 bar at most in `paper`, its velocity step included).
//! A transducer reading within (cavitation, relief) — and, for a jump, read so in the period
//! before — is flagged when
//! - it repeats itself [`MonitorSettings::freeze_ticks`] periods while the joint moves by more
//!   than [`MonitorSettings::freeze_motion`], or
//! - its increment jumps by more than [`MonitorSettings::pressure_threshold`] (Pa) from the last
//!   one used: a step no flow can make in one period of a machine within its envelope (an
//!   overloaded one's start can: `paper` with 4000 kg moves a vane's by 115 bar in its second
//!   period, and is flagged).
//!
//! A flagged pressure is replaced by the one the force the dynamics expect implies with the
//! other chamber, the actuator's last required pressure force f_pr (A_a p_a − A_b p_b = f_pr),
//! so that the force loop sees no error it cannot trust; with both chambers flagged chamber B
//! keeps its last reading used. The flag clears once the transducer changes again and agrees
//! with its replacement within half the threshold, or has moved without a jump for ten freeze
//! windows (100 ms by default): one transducer per chamber has no partner to tell a persisting
//! offset from the pressure, so a bias step is isolated for that long and then taken as read.
//!
//! The two wrist sensors of a held object ([`WristPair`]) are checked for a dead reading only: one
//! that repeats itself bit for bit `freeze_ticks` periods while the other changes (a dropout
//! reads a constant zero). Their steps are no sign of a fault: the rigid grasps pass a contact's
//! or an acceleration's wrench to both within a period (12 kN in one period on
//! `pick-carry-place`'s table), and the net wrench they must sum to, the object's M_O a + G,
//! is not measured (docs/theory.md §2.6). A dead wrist is replaced by the one the other implies
//! with the net wrench of the last period both were read: ^{Ti}F = U_i⁻¹ (F_O − U_j ^{Tj}F), so
//! that the internal wrench is the other's change; the object's adaptation is held meanwhile.
//! Its flag clears once it changes again and agrees with its replacement within
//! [`MonitorSettings::wrist_threshold`].

use dualarm_model::body_tree::DOF;
use dualarm_model::internal_force::net_wrench;
use dualarm_model::machine::ArmSetup;
use dualarm_model::{ArmMeasurements, Pose, Wrench};
use nalgebra::Matrix6;

/// Thresholds of the monitor (the scenario's `[monitor]` table; docs/usage.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorSettings {
    /// Largest |r| of two consistent readings (rad).
    pub angle_threshold: f64,
    /// Periods a reading must repeat itself exactly, its partner moving, to be frozen.
    pub freeze_ticks: u32,
    /// How far (rad) the partner must move over those periods.
    pub freeze_motion: f64,
    /// Largest jump of a chamber pressure's one-period increment (Pa).
    pub pressure_threshold: f64,
    /// Largest force (N) by which a wrist reading handed back may differ from its replacement.
    pub wrist_threshold: f64,
}

/// Which of a joint's two position sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sensor {
    /// The joint encoder.
    #[default]
    Encoder,
    /// The actuator's stroke sensor (a vane's angle sensor).
    Stroke,
    /// Chamber A's pressure transducer.
    PressureA,
    /// Chamber B's pressure transducer.
    PressureB,
    /// The wrist force/torque sensor.
    Wrist,
    /// A valve, checked against its chambers ([`crate::valve_check`]).
    Valve,
}

impl Sensor {
    /// Its name in warnings and docs.
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Encoder => "encoder",
            Sensor::Stroke => "stroke",
            Sensor::PressureA => "chamber A pressure",
            Sensor::PressureB => "chamber B pressure",
            Sensor::Wrist => "wrist sensor",
            Sensor::Valve => "valve",
        }
    }

    /// The angle sensor's partner; a pressure is checked against the force, not a partner.
    fn partner(self) -> Sensor {
        match self {
            Sensor::Encoder => Sensor::Stroke,
            _ => Sensor::Encoder,
        }
    }
}

/// What disagreed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// The reading stopped changing while its partner moved.
    Frozen,
    /// The two readings departed by more than the threshold (a pressure: its increment jumped).
    Departed,
}

/// One flag raised or cleared, for the log and the warnings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MonitorEvent {
    /// Arm (0 = left).
    pub arm: usize,
    /// Joint (0-based).
    pub joint: usize,
    /// The reading flagged.
    pub sensor: Sensor,
    /// Why; `None` when the flag clears.
    pub cause: Option<Cause>,
    /// r at that period (rad); for a pressure, the jump of its increment (Pa).
    pub disagreement: f64,
}

/// What the monitor remembers of one chamber's pressure transducer between periods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChamberWatch {
    /// The last reading, `None` before the first.
    pub last: Option<f64>,
    /// The last pressure used (the reading, or its replacement while flagged).
    pub used: f64,
    /// The last increment of the pressure used.
    pub increment: f64,
    /// The last increment of the reading.
    pub raw_increment: f64,
    /// Periods the reading has repeated itself.
    pub still: u32,
    /// Periods the reading has changed without a jump beyond the threshold.
    pub smooth: u32,
    /// The joint's angle when the reading last changed.
    pub angle_at_change: f64,
    /// Why it is flagged.
    pub flag: Option<Cause>,
}

/// What the monitor remembers of one joint between periods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointWatch {
    /// The last readings (encoder, stroke), `None` before the first.
    pub last: Option<(f64, f64)>,
    /// Their last per-period increments, in joint-angle units.
    pub increments: (f64, f64),
    /// The jumps of each reading's increment, decayed over the freeze window.
    pub jumps: (f64, f64),
    /// Periods each reading has repeated itself.
    pub still: (u32, u32),
    /// The partner's reading (angle units) when each reading last changed.
    pub partner_at_change: (f64, f64),
    /// The flagged reading and why.
    pub flag: Option<(Sensor, Cause)>,
    /// The angle last used for the joint (the Newton start of the encoder's replacement).
    pub angle: f64,
    /// The chambers' transducers (A, B).
    pub chambers: [ChamberWatch; 2],
    /// The actuator's required pressure force f_pr of the last tick, `None` before the first.
    pub required_force: Option<f64>,
}

/// Which of a joint's readings are replaced this period: the adaptation each feeds is held.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Held {
    /// An angle (the encoder or the stroke): every body's estimates and the actuator's.
    pub angle: bool,
    /// A chamber pressure: the actuator's estimates.
    pub pressure: bool,
}

impl Held {
    /// Whether any reading is.
    pub fn any(self) -> bool {
        self.angle || self.pressure
    }
}

/// The monitor's state: one watch per joint of each of `ARMS` arms.
pub type MonitorState<const ARMS: usize = 2> = [[JointWatch; DOF]; ARMS];

/// The monitor of a machine's `ARMS` arms (both of the dual-arm machine; the one of the
/// single-arm experiment): their drives and geometry, and the thresholds.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorMonitor<const ARMS: usize = 2> {
    /// The arms as the controllers know them: arm 1 (left) first.
    pub arms: [ArmSetup; ARMS],
    /// The thresholds.
    pub settings: MonitorSettings,
}

impl<const ARMS: usize> SensorMonitor<ARMS> {
    /// The stroke the encoder angle `q` implies and its lever l′ = dx̂/dq.
    fn implied_stroke(&self, arm: usize, joint: usize, q: f64) -> (f64, f64) {
        let (x, _, lever) = self.arms[arm].stroke(joint, q, 0.0);
        (x, lever)
    }

    /// The angle whose implied stroke is `x`, by Newton's method from `start` (the triangle is
    /// monotonic over the joint's range; two steps from the last period's angle reach rounding).
    fn implied_angle(&self, arm: usize, joint: usize, x: f64, start: f64) -> f64 {
        let mut q = start;
        for _ in 0..3 {
            let (xq, lever) = self.implied_stroke(arm, joint, q);
            q -= (xq - x) / lever;
        }
        q
    }

    /// Checks one period's readings `m` (arm 1 first), replaces the flagged ones in place, and
    /// reports each flag raised or cleared to `event`. Returns which joints have a flagged
    /// reading, and which (their adaptation is to be held).
    pub fn check(
        &self,
        state: &mut MonitorState<ARMS>,
        m: &mut [ArmMeasurements; ARMS],
        mut event: impl FnMut(MonitorEvent),
    ) -> [[Held; DOF]; ARMS] {
        let s = &self.settings;
        // A jump stays visible over the freeze window, then fades.
        let decay = 1.0 - 1.0 / f64::from(s.freeze_ticks.max(1));
        let mut flagged = [[Held::default(); DOF]; ARMS];
        for (arm, readings) in m.iter_mut().enumerate() {
            for joint in 0..DOF {
                let w = &mut state[arm][joint];
                let (q, x) = (readings.q[joint], readings.strokes[joint]);
                let (x_hat, lever) = self.implied_stroke(arm, joint, q);
                let r = (x - x_hat) / lever;
                // The stroke in angle units about the encoder's angle: q + r.
                let x_angle = q + r;
                match w.last {
                    None => {
                        w.partner_at_change = (x_angle, q);
                        w.angle = q;
                    }
                    Some((q0, x0)) => {
                        let inc = (q - q0, (x - x0) / lever);
                        w.jumps = (
                            (inc.0 - w.increments.0).abs().max(decay * w.jumps.0),
                            (inc.1 - w.increments.1).abs().max(decay * w.jumps.1),
                        );
                        w.increments = inc;
                        if q.to_bits() == q0.to_bits() {
                            w.still.0 += 1;
                        } else {
                            w.still.0 = 0;
                            w.partner_at_change.0 = x_angle;
                        }
                        if x.to_bits() == x0.to_bits() {
                            w.still.1 += 1;
                        } else {
                            w.still.1 = 0;
                            w.partner_at_change.1 = q;
                        }
                    }
                }
                w.last = Some((q, x));
                let frozen = |sensor: Sensor| match sensor {
                    Sensor::Encoder => {
                        w.still.0 >= s.freeze_ticks
                            && (x_angle - w.partner_at_change.0).abs() > s.freeze_motion
                    }
                    Sensor::Stroke => {
                        w.still.1 >= s.freeze_ticks
                            && (q - w.partner_at_change.1).abs() > s.freeze_motion
                    }
                    Sensor::PressureA | Sensor::PressureB | Sensor::Wrist | Sensor::Valve => false,
                };
                let report = |sensor, cause| MonitorEvent {
                    arm,
                    joint,
                    sensor,
                    cause,
                    disagreement: r,
                };
                match w.flag {
                    None => {
                        let raised = if frozen(Sensor::Encoder) {
                            Some((Sensor::Encoder, Cause::Frozen))
                        } else if frozen(Sensor::Stroke) {
                            Some((Sensor::Stroke, Cause::Frozen))
                        } else if r.abs() > s.angle_threshold {
                            let blamed = if w.jumps.0 >= w.jumps.1 {
                                Sensor::Encoder
                            } else {
                                Sensor::Stroke
                            };
                            Some((blamed, Cause::Departed))
                        } else {
                            None
                        };
                        if let Some((sensor, cause)) = raised {
                            w.flag = raised;
                            event(report(sensor, Some(cause)));
                        }
                    }
                    Some((sensor, _)) => {
                        // An angle flag names the encoder or the stroke.
                        let moving = match sensor {
                            Sensor::Encoder => w.still.0 == 0,
                            _ => w.still.1 == 0,
                        };
                        if moving && r.abs() <= 0.5 * s.angle_threshold && !frozen(sensor.partner())
                        {
                            w.flag = None;
                            event(report(sensor, None));
                        }
                    }
                }
                match w.flag {
                    Some((Sensor::Encoder, _)) => {
                        let qr = self.implied_angle(arm, joint, x, w.angle);
                        readings.q[joint] = qr;
                        w.angle = qr;
                    }
                    Some((Sensor::Stroke, _)) => {
                        readings.strokes[joint] = x_hat;
                        w.angle = q;
                    }
                    _ => w.angle = q,
                }
                flagged[arm][joint] = Held {
                    angle: w.flag.is_some(),
                    pressure: self.check_pressures(arm, joint, w, readings, &mut event),
                };
            }
        }
        flagged
    }

    /// The chamber pressures of one joint (its angle already checked, `readings` holding the
    /// angle used): flags, clears and replaces them in place. Returns whether one is replaced.
    fn check_pressures(
        &self,
        arm: usize,
        joint: usize,
        w: &mut JointWatch,
        readings: &mut ArmMeasurements,
        event: &mut impl FnMut(MonitorEvent),
    ) -> bool {
        let s = &self.settings;
        let q = readings.q[joint];
        let raw = readings.pressures[joint];
        let chambers = &self.arms[arm].actuators[joint].model.chambers;
        // Outside (cavitation, relief) the continuity argument does not hold: a cavitated
        // chamber's pressure stops changing, a relief valve cuts its rise within a period.
        let (low, high) = (chambers.fluid.cavitation_pressure, chambers.relief.pressure);
        let within = |p: f64| p > low && p < high;
        let sensors = [Sensor::PressureA, Sensor::PressureB];
        let mut jump = [0.0; 2];
        let mut checked = [false; 2];
        for (k, c) in w.chambers.iter_mut().enumerate() {
            let p = raw[k];
            checked[k] = within(p);
            match c.last {
                None => {
                    c.used = p;
                    c.angle_at_change = q;
                }
                Some(p0) => {
                    checked[k] &= within(p0);
                    jump[k] = (p - c.used - c.increment).abs();
                    if p.to_bits() == p0.to_bits() {
                        c.still += 1;
                        c.smooth = 0;
                    } else {
                        c.still = 0;
                        c.angle_at_change = q;
                        // Against the reading's own last change, not the replacement's.
                        let own = (p - p0 - c.raw_increment).abs();
                        c.smooth = if own > s.pressure_threshold {
                            0
                        } else {
                            c.smooth + 1
                        };
                    }
                    c.raw_increment = p - p0;
                }
            }
            c.last = Some(p);
        }
        // The replacements the required force implies, chamber B first (it keeps its last
        // pressure used when both are flagged).
        let replaced = |w: &JointWatch| -> [f64; 2] {
            let f = w.required_force;
            let [a, b] = &w.chambers;
            let pb = match (b.flag, a.flag, f) {
                (None, _, _) => raw[1],
                (Some(_), None, Some(f)) => (chambers.area_a * raw[0] - f) / chambers.area_b,
                (Some(_), _, _) => b.used,
            };
            let pa = match (a.flag, f) {
                (None, _) => raw[0],
                (Some(_), Some(f)) => (f + chambers.area_b * pb) / chambers.area_a,
                (Some(_), None) => a.used,
            };
            [pa, pb]
        };
        for k in 0..2 {
            let c = &w.chambers[k];
            let frozen =
                c.still >= s.freeze_ticks && (q - c.angle_at_change).abs() > s.freeze_motion;
            let report = |cause| MonitorEvent {
                arm,
                joint,
                sensor: sensors[k],
                cause,
                disagreement: jump[k],
            };
            match c.flag {
                None if !checked[k] => {}
                None => {
                    let cause = if frozen {
                        Some(Cause::Frozen)
                    } else if jump[k] > s.pressure_threshold {
                        Some(Cause::Departed)
                    } else {
                        None
                    };
                    if cause.is_some() {
                        w.chambers[k].flag = cause;
                        event(report(cause));
                    }
                }
                Some(_) => {
                    // Handed back once it agrees with its replacement, or once it has moved
                    // smoothly for ten freeze windows: with one transducer per chamber an offset
                    // that persists cannot be told from the pressure, and a replacement kept
                    // longer leaves the force loop open on the required force.
                    let agrees = (raw[k] - replaced(w)[k]).abs() <= 0.5 * s.pressure_threshold;
                    let settled = c.smooth >= 10 * s.freeze_ticks;
                    if c.still == 0 && (agrees || settled) {
                        w.chambers[k].flag = None;
                        event(report(None));
                    }
                }
            }
        }
        let used = replaced(w);
        for (k, c) in w.chambers.iter_mut().enumerate() {
            c.increment = used[k] - c.used;
            c.used = used[k];
        }
        readings.pressures[joint] = used;
        w.chambers.iter().any(|c| c.flag.is_some())
    }
}

/// What the monitor remembers of the two wrist sensors between periods.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WristWatch {
    /// The last readings (arm 1 first), `None` before the first.
    pub last: Option<[Wrench; 2]>,
    /// Periods each reading has repeated itself.
    pub still: [u32; 2],
    /// Periods in a row each reading has changed.
    pub moving: [u32; 2],
    /// Which readings are flagged (frozen, the one cause a wrist is checked for).
    pub flagged: [bool; 2],
    /// The net wrench at {O} of the last period both readings were used as read.
    pub net: Wrench,
    /// The readings the controller was last given.
    pub used: [Wrench; 2],
}

/// The wrist sensors of the two arms that hold one object: the grasps' ^O U_Ti and their
/// inverses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristPair {
    u: [Matrix6<f64>; 2],
    u_inverse: [Matrix6<f64>; 2],
}

impl WristPair {
    /// The pair of the grasps `grasp` ({Ti} in {O}, arm 1 first).
    pub fn new(grasp: &[Pose; 2]) -> Self {
        Self {
            u: grasp.map(|g| g.u()),
            u_inverse: grasp.map(|g| g.inverse().u()),
        }
    }

    /// Checks one period's wrist readings in `m`, replaces a dead one in place and reports each
    /// flag raised or cleared to `event` (its `joint` is [`DOF`], the flange). Returns whether
    /// one is replaced (the object's adaptation is to be held).
    pub fn check(
        &self,
        settings: &MonitorSettings,
        w: &mut WristWatch,
        m: &mut [ArmMeasurements; 2],
        mut event: impl FnMut(MonitorEvent),
    ) -> bool {
        let raw = [m[0].wrist, m[1].wrist];
        if let Some(last) = w.last {
            for i in 0..2 {
                let same = raw[i]
                    .iter()
                    .zip(last[i].iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                (w.still[i], w.moving[i]) = if same {
                    (w.still[i] + 1, 0)
                } else {
                    (0, w.moving[i] + 1)
                };
            }
        }
        w.last = Some(raw);
        let replacement = |i: usize| self.u_inverse[i] * (w.net - self.u[1 - i] * raw[1 - i]);
        let report = |arm, cause, disagreement| MonitorEvent {
            arm,
            joint: DOF,
            sensor: Sensor::Wrist,
            cause,
            disagreement,
        };
        for (i, reading) in raw.iter().enumerate() {
            let partner_moves = w.still[1 - i] == 0 && !w.flagged[1 - i];
            if !w.flagged[i] {
                if w.still[i] >= settings.freeze_ticks && partner_moves {
                    w.flagged[i] = true;
                    event(report(i, Some(Cause::Frozen), 0.0));
                }
            } else {
                // Handed back once it agrees with its replacement, or once it has changed every
                // period for a freeze window: alive again, what it then disagrees by is the
                // object's net wrench that changed since the flag.
                let off = (reading - replacement(i)).fixed_rows::<3>(0).norm();
                let alive = w.moving[i] >= settings.freeze_ticks;
                if w.still[i] == 0 && (off <= settings.wrist_threshold || alive) {
                    w.flagged[i] = false;
                    event(report(i, None, off));
                }
            }
        }
        match w.flagged {
            [false, false] => w.net = net_wrench(&self.u[0], &self.u[1], &raw[0], &raw[1]),
            // Neither can be implied: both keep the last pair used.
            [true, true] => (0..2).for_each(|i| m[i].wrist = w.used[i]),
            flagged => {
                let i = usize::from(flagged[1]);
                m[i].wrist = replacement(i);
            }
        }
        w.used = [m[0].wrist, m[1].wrist];
        w.flagged.contains(&true)
    }
}
