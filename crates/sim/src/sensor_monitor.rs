//! The sensor monitor of a run ([`dualarm_vdc_core::monitor`], the scenario's `[monitor]`), of
//! both arms of a dual-arm run or of the single arm's: each period it checks the readings the
//! controller is about to see, hands the controller the replaced ones, and keeps what it
//! flagged, with the time, for the log and the run's warnings.

use crate::scenario::spec::MonitorSpec;
use crate::setup::Setup;
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64, visit_option};
use dualarm_model::machine::ArmSetup;
use dualarm_model::{ArmMeasurements, DOF, Wrench};
use dualarm_vdc_core::arm_controller::{ArmController, ArmControllerState, ArmTick, FlangeCommand};
use dualarm_vdc_core::dual_arm::{DualArmController, DualTick};
use dualarm_vdc_core::monitor::{
    Cause, JointWatch, MonitorEvent, MonitorSettings, MonitorState, Sensor, SensorMonitor,
};
use dualarm_vdc_core::object_controller::ObjectDesired;

/// The channels of a dual-arm run whose monitor is on.
pub mod channels {
    crate::log::declare_channels! {
        sensor_flags = crate::log::shared::two_arms::SENSOR_FLAGS;
    }

    /// The channels of a single-arm run whose monitor is on.
    pub mod one_arm {
        crate::log::declare_channels! {
            sensor_flags = crate::log::shared::one_arm::SENSOR_FLAGS;
        }
    }
}

/// What the monitor flagged on one joint over a run: its first flag (time, event), when the
/// last flag cleared, and how many were raised. Fixed in size, so that a saved state carries it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointRecord {
    /// The first flag raised: its time (s) and event.
    pub first: Option<(f64, MonitorEvent)>,
    /// When the last flag cleared (s).
    pub cleared: Option<f64>,
    /// How many flags were raised.
    pub raised: usize,
}

/// A run's monitor of its `ARMS` arms: the checks, their memory, and what it flagged on each
/// joint.
#[derive(Clone, Debug)]
pub struct RunMonitor<const ARMS: usize = 2> {
    monitor: SensorMonitor<ARMS>,
    state: MonitorState<ARMS>,
    records: [[JointRecord; DOF]; ARMS],
    held: [[bool; DOF]; ARMS],
}

impl RunMonitor {
    /// The monitor of a dual-arm set-up's `[monitor]`, over both arms as the controllers know
    /// them; `None` when it is off.
    pub fn of(setup: &Setup) -> Option<Self> {
        Self::new(&setup.scenario().spec.monitor, setup.plant().arms.clone())
    }
}

impl<const ARMS: usize> RunMonitor<ARMS> {
    /// The monitor `spec` describes over `arms` (arm 1 first); `None` when it is off.
    pub fn new(spec: &MonitorSpec, arms: [ArmSetup; ARMS]) -> Option<Self> {
        spec.enabled.then(|| Self {
            monitor: SensorMonitor {
                arms,
                settings: MonitorSettings {
                    angle_threshold: spec.angle_threshold,
                    freeze_ticks: spec.freeze_ticks,
                    freeze_motion: spec.freeze_motion,
                },
            },
            state: [[JointWatch::default(); DOF]; ARMS],
            records: [[JointRecord::default(); DOF]; ARMS],
            held: [[false; DOF]; ARMS],
        })
    }

    /// Checks the readings `m` of the period at `t`, replacing the flagged ones in place.
    fn check(&mut self, t: f64, m: &mut [ArmMeasurements; ARMS]) {
        let records = &mut self.records;
        self.held = self.monitor.check(&mut self.state, m, |e| {
            let r = &mut records[e.arm][e.joint];
            if e.cause.is_some() {
                r.first.get_or_insert((t, e));
                r.raised += 1;
            } else {
                r.cleared = Some(t);
            }
        });
    }

    /// Whether a reading is replaced this period.
    fn any_held(&self) -> bool {
        self.held.iter().flatten().any(|&h| h)
    }

    /// Puts back the estimates the period's tick adapted from a replaced reading: every body of
    /// an arm with one (its kinematics use every joint's angle), and that joint's actuator's.
    /// `before` is the arms' states before the tick.
    fn hold(&self, before: &[ArmControllerState; ARMS], after: &mut [ArmControllerState; ARMS]) {
        for (arm, held) in self.held.iter().enumerate() {
            if !held.iter().any(|&h| h) {
                continue;
            }
            after[arm].bodies = before[arm].bodies;
            for j in (0..DOF).filter(|&j| held[j]) {
                after[arm].actuators[j].estimates = before[arm].actuators[j].estimates;
            }
        }
    }

    /// This period's flags, as the `sensor_flags` channel logs them.
    pub fn flags(&self) -> [[f64; DOF]; ARMS] {
        self.state.map(|arm| {
            arm.map(|w| match w.flag {
                None => 0.0,
                Some((Sensor::Encoder, _)) => 1.0,
                Some((Sensor::Stroke, _)) => 2.0,
            })
        })
    }

    /// What it flagged on each joint so far (arm 1 first).
    pub fn records(&self) -> &[[JointRecord; DOF]; ARMS] {
        &self.records
    }

    /// One sentence per joint flagged: when first, which reading, what disagreed, until when.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for r in self.records.iter().flatten() {
            let Some((t, e)) = r.first else { continue };
            let what = match e.cause {
                Some(Cause::Frozen) => format!(
                    "stopped changing for {} periods while its partner moved",
                    self.monitor.settings.freeze_ticks
                ),
                _ => format!(
                    "departed from its partner by {:.3e} rad (threshold {:.1e} rad)",
                    e.disagreement, self.monitor.settings.angle_threshold
                ),
            };
            let partner = match e.sensor {
                Sensor::Encoder => "the angle its stroke implies",
                Sensor::Stroke => "the stroke its encoder implies",
            };
            let cleared = match (r.cleared, self.state[e.arm][e.joint].flag) {
                (Some(tc), None) => format!("{tc:.3} s"),
                _ => "the end of the run".to_owned(),
            };
            let times = if r.raised > 1 {
                format!(" (flagged {} times)", r.raised)
            } else {
                String::new()
            };
            out.push(format!(
                "sensor monitor: at {t:.3} s arm {} J{} {} {what}; replaced by {partner}, its \
                 adaptation held, until {cleared}{times}",
                e.arm + 1,
                e.joint + 1,
                e.sensor.name(),
            ));
        }
        out
    }

    /// Visits the monitor's memory and records as exact bits.
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        for (i, (arm, records)) in self.state.iter_mut().zip(&mut self.records).enumerate() {
            for (j, (w, r)) in arm.iter_mut().zip(records).enumerate() {
                let name = |f: &'static str| move || format!("monitor.arm{}.J{}.{f}", i + 1, j + 1);
                visit_option(v, &name("first"), &mut r.first, |v, (t, e)| {
                    visit_f64(v, &name("first.time"), t);
                    visit_f64(v, &name("first.disagreement"), &mut e.disagreement);
                    let mut flag = flag_code(Some((e.sensor, e.cause.unwrap_or(Cause::Departed))));
                    v.word(&name("first.flag"), &mut flag);
                    let (sensor, cause) =
                        flag_of(flag).unwrap_or((Sensor::Encoder, Cause::Departed));
                    (e.arm, e.joint, e.sensor, e.cause) = (i, j, sensor, Some(cause));
                });
                visit_option(v, &name("cleared"), &mut r.cleared, |v, t| {
                    visit_f64(v, &name("cleared.time"), t)
                });
                visit_count(v, &name("raised"), &mut r.raised);
                visit_option(v, &name("last"), &mut w.last, |v, (q, x)| {
                    visit_f64(v, &name("last.encoder"), q);
                    visit_f64(v, &name("last.stroke"), x);
                });
                for (f, x) in [
                    ("increments.encoder", &mut w.increments.0),
                    ("increments.stroke", &mut w.increments.1),
                    ("jumps.encoder", &mut w.jumps.0),
                    ("jumps.stroke", &mut w.jumps.1),
                    ("partner_at_change.encoder", &mut w.partner_at_change.0),
                    ("partner_at_change.stroke", &mut w.partner_at_change.1),
                    ("angle", &mut w.angle),
                ] {
                    visit_f64(v, &name(f), x);
                }
                for (f, n) in [
                    ("still.encoder", &mut w.still.0),
                    ("still.stroke", &mut w.still.1),
                ] {
                    let mut word = u64::from(*n);
                    v.word(&name(f), &mut word);
                    *n = word as u32;
                }
                let mut flag = flag_code(w.flag);
                v.word(&name("flag"), &mut flag);
                w.flag = flag_of(flag);
            }
        }
    }
}

/// One period of a controller `target` at `t` on the sensors' readings `m`, through `monitor`
/// when there is one: `tick` sees the readings it passed or replaced, and the estimates the
/// period adapted from a replaced one are put back in the arms' states `states` reaches.
fn monitored<T: ?Sized, R, const ARMS: usize>(
    monitor: Option<&mut RunMonitor<ARMS>>,
    t: f64,
    m: &[ArmMeasurements; ARMS],
    target: &mut T,
    states: fn(&mut T) -> &mut [ArmControllerState; ARMS],
    tick: impl FnOnce(&mut T, &[ArmMeasurements; ARMS]) -> R,
) -> R {
    let Some(monitor) = monitor else {
        return tick(target, m);
    };
    let mut used = *m;
    monitor.check(t, &mut used);
    let before = monitor.any_held().then(|| *states(target));
    let out = tick(target, &used);
    if let Some(before) = before {
        monitor.hold(&before, states(target));
    }
    out
}

/// One period of a dual-arm `control` at `t` on the sensors' readings `m`, through `monitor`
/// when there is one ([`RunMonitor`]). The closed loop and the controller FMU tick through it,
/// so that a machine running the FMU has the run's monitor.
pub fn tick(
    monitor: Option<&mut RunMonitor>,
    t: f64,
    m: &[ArmMeasurements; 2],
    desired: &ObjectDesired,
    control: &mut dyn DualArmController,
    out: &mut DualTick,
) {
    monitored(
        monitor,
        t,
        m,
        control,
        |c| c.arm_states(),
        |c, m| c.tick_into(m, desired, out),
    );
}

/// One period of the single arm's `controller` (its `state`) at `t` on the readings `m`,
/// through `monitor` when there is one, towards `command` with the flange wrench `tip`.
pub fn tick_one_arm(
    monitor: Option<&mut RunMonitor<1>>,
    t: f64,
    m: &ArmMeasurements,
    controller: &ArmController,
    state: &mut ArmControllerState,
    command: &FlangeCommand,
    tip: &Wrench,
) -> ArmTick {
    monitored(
        monitor,
        t,
        std::array::from_ref(m),
        state,
        std::array::from_mut,
        |s, [m]| controller.tick(s, m, command, tip),
    )
}

/// A flag as one word for the saved state: 0 none, 1–4 (sensor, cause).
fn flag_code(flag: Option<(Sensor, Cause)>) -> u64 {
    match flag {
        None => 0,
        Some((Sensor::Encoder, Cause::Frozen)) => 1,
        Some((Sensor::Encoder, Cause::Departed)) => 2,
        Some((Sensor::Stroke, Cause::Frozen)) => 3,
        Some((Sensor::Stroke, Cause::Departed)) => 4,
    }
}

/// The flag of a word of [`flag_code`].
fn flag_of(code: u64) -> Option<(Sensor, Cause)> {
    match code {
        1 => Some((Sensor::Encoder, Cause::Frozen)),
        2 => Some((Sensor::Encoder, Cause::Departed)),
        3 => Some((Sensor::Stroke, Cause::Frozen)),
        4 => Some((Sensor::Stroke, Cause::Departed)),
        _ => None,
    }
}
