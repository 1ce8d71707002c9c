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

use dualarm_model::ArmMeasurements;
use dualarm_model::body_tree::DOF;
use dualarm_model::machine::ArmSetup;

/// Thresholds of the monitor (the scenario's `[monitor]` table; docs/usage.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonitorSettings {
    /// Largest |r| of two consistent readings (rad).
    pub angle_threshold: f64,
    /// Periods a reading must repeat itself exactly, its partner moving, to be frozen.
    pub freeze_ticks: u32,
    /// How far (rad) the partner must move over those periods.
    pub freeze_motion: f64,
}

/// Which of a joint's two position sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sensor {
    /// The joint encoder.
    #[default]
    Encoder,
    /// The actuator's stroke sensor (a vane's angle sensor).
    Stroke,
}

impl Sensor {
    /// Its name in warnings and docs.
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Encoder => "encoder",
            Sensor::Stroke => "stroke",
        }
    }

    fn partner(self) -> Sensor {
        match self {
            Sensor::Encoder => Sensor::Stroke,
            Sensor::Stroke => Sensor::Encoder,
        }
    }
}

/// What disagreed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cause {
    /// The reading stopped changing while its partner moved.
    Frozen,
    /// The two readings departed by more than the threshold.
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
    /// r at that period (rad).
    pub disagreement: f64,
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
    /// reading (their adaptation is to be held).
    pub fn check(
        &self,
        state: &mut MonitorState<ARMS>,
        m: &mut [ArmMeasurements; ARMS],
        mut event: impl FnMut(MonitorEvent),
    ) -> [[bool; DOF]; ARMS] {
        let s = &self.settings;
        // A jump stays visible over the freeze window, then fades.
        let decay = 1.0 - 1.0 / f64::from(s.freeze_ticks.max(1));
        let mut flagged = [[false; DOF]; ARMS];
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
                        let moving = match sensor {
                            Sensor::Encoder => w.still.0 == 0,
                            Sensor::Stroke => w.still.1 == 0,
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
                    None => w.angle = q,
                }
                flagged[arm][joint] = w.flag.is_some();
            }
        }
        flagged
    }
}
