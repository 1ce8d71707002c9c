//! The sensor monitor of a run ([`dualarm_vdc_core::monitor`], the scenario's `[monitor]`), of
//! both arms of a dual-arm run (their joints and the two wrists) or of the single arm's joints:
//! each period it checks the readings the controller is about to see, hands the controller the
//! replaced ones, holds the estimates a replaced reading fed, and keeps what it flagged, with
//! the time, for the log and the run's warnings.

use crate::scenario::spec::MonitorSpec;
use crate::setup::Setup;
use dualarm_model::bits::{
    BitsVisitor, visit_count, visit_f64, visit_f64s, visit_flag, visit_option,
};
use dualarm_model::machine::ArmSetup;
use dualarm_model::regressor::Parameters;
use dualarm_model::{ArmMeasurements, DOF, Wrench};
use dualarm_vdc_core::arm_controller::{ArmController, ArmControllerState, ArmTick, FlangeCommand};
use dualarm_vdc_core::dual_arm::{DualArmController, DualTick};
use dualarm_vdc_core::hydraulic_control::ActuatorEstimates;
use dualarm_vdc_core::monitor::{
    Cause, Held, JointWatch, MonitorEvent, MonitorSettings, MonitorState, Sensor, SensorMonitor,
    WristPair, WristWatch,
};
use dualarm_vdc_core::object_controller::ObjectDesired;
use dualarm_vdc_core::valve_check::{self, ValveCheck, ValveCheckSettings, ValveModel, ValveWatch};

/// The channels of a dual-arm run whose monitor is on.
pub mod channels {
    crate::log::declare_channels! {
        sensor_flags = crate::log::shared::two_arms::SENSOR_FLAGS;
        wrist_flags: "wrist_flags", [2], "1", "The sensor monitor's flag per wrist sensor, arm 1 then arm 2: 0 read, 1 dead (repeated itself while the other changed) and replaced by the one the other implies with the last net wrench (logged while monitor.enabled).";
    }

    /// The channels of a single-arm run whose monitor is on.
    pub mod one_arm {
        crate::log::declare_channels! {
            sensor_flags = crate::log::shared::one_arm::SENSOR_FLAGS;
        }
    }
}

/// What the monitor flagged on one joint's angle readings (or its chamber pressures) over a run:
/// its first flag (time, event), when the last flag cleared, and how many were raised. Fixed in
/// size, so that a saved state carries it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointRecord {
    /// The first flag raised: its time (s) and event.
    pub first: Option<(f64, MonitorEvent)>,
    /// When the last flag cleared (s).
    pub cleared: Option<f64>,
    /// How many flags were raised.
    pub raised: usize,
}

impl JointRecord {
    /// Takes in a flag raised (`e.cause` some) or cleared at `t`.
    fn record(&mut self, t: f64, e: MonitorEvent) {
        if e.cause.is_some() {
            self.first.get_or_insert((t, e));
            self.raised += 1;
        } else {
            self.cleared = Some(t);
        }
    }

    /// Until when its reading was replaced, for a warning: the last clearing's time, or the
    /// end of the run while it is `still_flagged`, and how many flags if more than one.
    fn until(&self, still_flagged: bool) -> String {
        let cleared = match (self.cleared, still_flagged) {
            (Some(tc), false) => format!("{tc:.3} s"),
            _ => "the end of the run".to_owned(),
        };
        if self.raised > 1 {
            format!("{cleared} (flagged {} times)", self.raised)
        } else {
            cleared
        }
    }
}

/// A run's monitor of its `ARMS` arms: the checks, their memory, and what it flagged on each
/// joint.
#[derive(Clone, Debug)]
pub struct RunMonitor<const ARMS: usize = 2> {
    monitor: SensorMonitor<ARMS>,
    state: MonitorState<ARMS>,
    /// Per joint: its angle readings' record and its pressures'.
    records: [[[JointRecord; 2]; DOF]; ARMS],
    held: [[Held; DOF]; ARMS],
    /// The wrist sensors of a held object (a dual-arm run's).
    wrists: Option<WristMonitor>,
    /// Each valve checked against its chambers.
    valves: ValveMonitor<ARMS>,
}

/// The valve check of a run: the settings, each actuator's geometry as the controller knows it,
/// the watches and what each valve's check did.
#[derive(Clone, Debug)]
struct ValveMonitor<const ARMS: usize> {
    enabled: bool,
    settings: ValveCheckSettings,
    models: [[ValveModel; DOF]; ARMS],
    watch: [[ValveWatch; DOF]; ARMS],
    records: [[JointRecord; DOF]; ARMS],
}

/// The wrist check of a dual-arm run: the pair, its memory, what it flagged on each wrist, and
/// whether a wrist is replaced this period.
#[derive(Clone, Debug)]
struct WristMonitor {
    pair: WristPair,
    watch: WristWatch,
    records: [JointRecord; 2],
    held: bool,
}

impl RunMonitor {
    /// The monitor of a dual-arm set-up's `[monitor]`, over both arms as the controllers know
    /// them and the wrists of the object's grasps; `None` when it is off.
    pub fn of(setup: &Setup) -> Option<Self> {
        let object = &setup.plant().object;
        let spec = &setup.scenario().spec.monitor;
        let dt = setup.plant().settings.control_period;
        Self::new(spec, setup.plant().arms.clone(), dt).map(|m| Self {
            wrists: Some(WristMonitor {
                pair: WristPair::new(&[*object.grasp(0), *object.grasp(1)]),
                watch: WristWatch::default(),
                records: [JointRecord::default(); 2],
                held: false,
            }),
            ..m
        })
    }

    /// This period's wrist flags, as the `wrist_flags` channel logs them.
    pub fn wrist_flags(&self) -> [f64; 2] {
        self.wrists
            .as_ref()
            .map_or([0.0; 2], |w| w.watch.flagged.map(f64::from))
    }

    /// What it flagged on each wrist so far (arm 1 first).
    pub fn wrist_records(&self) -> [JointRecord; 2] {
        self.wrists
            .as_ref()
            .map_or([JointRecord::default(); 2], |w| w.records)
    }
}

impl<const ARMS: usize> RunMonitor<ARMS> {
    /// The monitor `spec` describes over `arms` (arm 1 first), sampled every `dt`; `None` when
    /// it is off.
    pub fn new(spec: &MonitorSpec, arms: [ArmSetup; ARMS], dt: f64) -> Option<Self> {
        if !spec.enabled {
            return None;
        }
        let settings = ValveCheckSettings {
            threshold: spec.valve_threshold,
            ticks: spec.freeze_ticks,
            excitation: spec.valve_excitation,
            cutoff_hz: spec.valve_cutoff_hz,
            averaging: spec.valve_averaging,
        };
        let valves = ValveMonitor {
            enabled: spec.valve_check,
            settings,
            models: std::array::from_fn(|i| {
                arms[i].actuators.map(|a| ValveModel::of(&a.model, dt))
            }),
            watch: [[ValveWatch::new(&settings, dt); DOF]; ARMS],
            records: [[JointRecord::default(); DOF]; ARMS],
        };
        Some(Self {
            monitor: SensorMonitor {
                arms,
                settings: MonitorSettings {
                    angle_threshold: spec.angle_threshold,
                    freeze_ticks: spec.freeze_ticks,
                    freeze_motion: spec.freeze_motion,
                    pressure_threshold: spec.pressure_threshold,
                    wrist_threshold: spec.wrist_threshold,
                },
            },
            state: [[JointWatch::default(); DOF]; ARMS],
            records: [[[JointRecord::default(); 2]; DOF]; ARMS],
            held: [[Held::default(); DOF]; ARMS],
            wrists: None,
            valves,
        })
    }

    /// Checks each valve whose readings were not replaced this period against its chambers
    /// (readings `m`, the arms' states `arms` after the tick, its commands `ticks`), rescaling the
    /// estimates of one whose flow has departed from them ([`valve_check`]).
    fn valves(
        &mut self,
        t: f64,
        m: &[ArmMeasurements; ARMS],
        arms: &mut [ArmControllerState; ARMS],
        ticks: [&ArmTick; ARMS],
    ) {
        let v = &mut self.valves;
        if !v.enabled {
            return;
        }
        for arm in 0..ARMS {
            for j in 0..DOF {
                let w = &mut v.watch[arm][j];
                // A replaced pressure is the required force's, not the chambers': no ratio.
                if self.held[arm][j].pressure {
                    w.pass(&v.models[arm][j], ticks[arm].commands[j]);
                    continue;
                }
                let was = w.flagged(&v.settings);
                let reading = (
                    m[arm].strokes[j],
                    m[arm].pressures[j][0],
                    m[arm].pressures[j][1],
                    m[arm].supply,
                );
                let found = valve_check::check(
                    &v.settings,
                    w,
                    &v.models[arm][j],
                    reading,
                    &mut arms[arm].actuators[j].estimates,
                    ticks[arm].commands[j],
                );
                if let ValveCheck::Rescaled(k) = found {
                    let now = w.flagged(&v.settings);
                    if now != was {
                        v.records[arm][j].record(
                            t,
                            MonitorEvent {
                                arm,
                                joint: j,
                                sensor: Sensor::Valve,
                                cause: now.then_some(Cause::Departed),
                                disagreement: k - 1.0,
                            },
                        );
                    }
                }
            }
        }
    }

    /// Checks the readings `m` of the period at `t`, replacing the flagged ones in place.
    fn check(&mut self, t: f64, m: &mut [ArmMeasurements; ARMS]) {
        let records = &mut self.records;
        self.held = self.monitor.check(&mut self.state, m, |e| {
            records[e.arm][e.joint][usize::from(is_pressure(e.sensor))].record(t, e)
        });
        let both: Option<&mut [ArmMeasurements; 2]> = (&mut m[..]).try_into().ok();
        if let (Some(w), Some(m)) = (&mut self.wrists, both) {
            let records = &mut w.records;
            w.held = w.pair.check(&self.monitor.settings, &mut w.watch, m, |e| {
                records[e.arm].record(t, e)
            });
        }
    }

    /// Whether a reading is replaced this period.
    fn any_held(&self) -> bool {
        self.held.iter().flatten().any(|h| h.any()) || self.wrists.as_ref().is_some_and(|w| w.held)
    }

    /// Puts back the estimates the period's tick adapted from a replaced reading: every body of
    /// an arm with a replaced angle (its kinematics use every joint's angle), and the actuator's
    /// of a joint with a replaced angle or pressure. `before` is the arms' states before the tick.
    fn hold(
        &self,
        before: &([ArmControllerState; ARMS], Option<Parameters>),
        after: (&mut [ArmControllerState; ARMS], Option<&mut Parameters>),
    ) {
        let (before, object_before) = before;
        let (after, object_after) = after;
        if let (true, Some(b), Some(a)) = (
            self.wrists.as_ref().is_some_and(|w| w.held),
            object_before,
            object_after,
        ) {
            *a = *b;
        }
        for (arm, held) in self.held.iter().enumerate() {
            if held.iter().any(|h| h.angle) {
                after[arm].bodies = before[arm].bodies;
            }
            for j in (0..DOF).filter(|&j| held[j].any()) {
                after[arm].actuators[j].estimates = before[arm].actuators[j].estimates;
            }
        }
    }

    /// Keeps each actuator's required pressure force of the period's tick (arm 1 first), which
    /// the next period's pressure check replaces a flagged chamber pressure from.
    fn required_forces(&mut self, ticks: [&ArmTick; ARMS]) {
        for (watches, tick) in self.state.iter_mut().zip(ticks) {
            for (w, &f) in watches.iter_mut().zip(&tick.required_pressure_forces) {
                w.required_force = Some(f);
            }
        }
    }

    /// This period's flags, as the `sensor_flags` channel logs them: 1 the encoder, 2 the
    /// stroke, 3 chamber A's pressure, 4 chamber B's, 5 the valve (an angle's flag before a
    /// pressure's, a reading's before the valve's).
    pub fn flags(&self) -> [[f64; DOF]; ARMS] {
        let v = &self.valves;
        std::array::from_fn(|arm| {
            std::array::from_fn(|j| {
                let w = &self.state[arm][j];
                match (w.flag, w.chambers.map(|c| c.flag.is_some())) {
                    (Some((Sensor::Encoder, _)), _) => 1.0,
                    (Some(_), _) => 2.0,
                    (None, [true, _]) => 3.0,
                    (None, [false, true]) => 4.0,
                    (None, [false, false]) if v.watch[arm][j].flagged(&v.settings) => 5.0,
                    (None, [false, false]) => 0.0,
                }
            })
        })
    }

    /// What it flagged on each joint so far (arm 1 first): its angle readings' record and its
    /// chamber pressures'.
    pub fn records(&self) -> &[[[JointRecord; 2]; DOF]; ARMS] {
        &self.records
    }

    /// How many flags it has raised so far, every reading's and valve's: a count that grows
    /// when a step raises one, so that a caller can tell without building the warnings.
    pub fn raised(&self) -> usize {
        let joints = self.records.iter().flatten().flatten();
        let valves = self.valves.records.iter().flatten();
        let wrists = self.wrists.iter().flat_map(|w| &w.records);
        joints.chain(valves).chain(wrists).map(|r| r.raised).sum()
    }

    /// What the valve check did on each joint so far (arm 1 first): its record and the product
    /// of the valve's rescalings.
    pub fn valve_records(&self) -> [[(JointRecord, f64); DOF]; ARMS] {
        let v = &self.valves;
        std::array::from_fn(|i| std::array::from_fn(|j| (v.records[i][j], v.watch[i][j].scale)))
    }

    /// One sentence per joint flagged: when first, which reading, what disagreed, until when.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let settings = &self.monitor.settings;
        for r in self.records.iter().flatten().flatten() {
            let Some((t, e)) = r.first else { continue };
            let what = match (e.cause, is_pressure(e.sensor)) {
                (Some(Cause::Frozen), false) => format!(
                    "stopped changing for {} periods while its partner moved",
                    settings.freeze_ticks
                ),
                (Some(Cause::Frozen), true) => format!(
                    "stopped changing for {} periods while the joint moved",
                    settings.freeze_ticks
                ),
                (_, false) => format!(
                    "departed from its partner by {:.3e} rad (threshold {:.1e} rad)",
                    e.disagreement, settings.angle_threshold
                ),
                (_, true) => format!(
                    "stepped by {:.3e} Pa in one period, more than any flow makes (threshold \
                     {:.1e} Pa)",
                    e.disagreement, settings.pressure_threshold
                ),
            };
            let partner = match e.sensor {
                Sensor::Encoder => "the angle its stroke implies",
                Sensor::Stroke => "the stroke its encoder implies",
                Sensor::PressureA | Sensor::PressureB => {
                    "the pressure the required force implies with the other chamber"
                }
                Sensor::Wrist => "the one the other wrist implies",
                Sensor::Valve => "",
            };
            let w = &self.state[e.arm][e.joint];
            let still_flagged = match e.sensor {
                Sensor::Encoder | Sensor::Stroke => w.flag.is_some(),
                Sensor::PressureA => w.chambers[0].flag.is_some(),
                Sensor::PressureB => w.chambers[1].flag.is_some(),
                // The wrists and the valves keep records of their own.
                Sensor::Wrist | Sensor::Valve => false,
            };
            let until = r.until(still_flagged);
            out.push(format!(
                "sensor monitor: at {t:.3} s arm {} J{} {} {what}; replaced by {partner}, its \
                 adaptation held, until {until}",
                e.arm + 1,
                e.joint + 1,
                e.sensor.name(),
            ));
        }
        let v = &self.valves;
        for (arm, records) in v.records.iter().enumerate() {
            for (j, r) in records.iter().enumerate() {
                let Some((t, e)) = r.first else { continue };
                let w = &v.watch[arm][j];
                let until = r.until(w.flagged(&v.settings));
                out.push(format!(
                    "sensor monitor: at {t:.3} s arm {} J{} valve passed {:.0} % of the flow its \
                     model gives (below {:.0} % for {} periods); its flow coefficients rescaled \
                     to the chambers' flows, its actuator's adaptation held, until {until}",
                    arm + 1,
                    j + 1,
                    100.0 * (1.0 + e.disagreement),
                    100.0 * (1.0 - v.settings.threshold),
                    v.settings.ticks,
                ));
            }
        }
        if let Some(w) = &self.wrists {
            for (i, r) in w.records.iter().enumerate() {
                let Some((t, _)) = r.first else { continue };
                let until = r.until(w.watch.flagged[i]);
                out.push(format!(
                    "sensor monitor: at {t:.3} s arm {} wrist sensor stopped changing for {} \
                     periods while the other arm's changed; replaced by the one the other wrist \
                     implies with the last net wrench, the object's adaptation held, until \
                     {until}",
                    i + 1,
                    settings.freeze_ticks
                ));
            }
        }
        out
    }

    /// Visits the monitor's memory and records as exact bits.
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        for (i, (arm, records)) in self.state.iter_mut().zip(&mut self.records).enumerate() {
            for (j, (w, [r, rp])) in arm.iter_mut().zip(records).enumerate() {
                let name = |f: &'static str| move || format!("monitor.arm{}.J{}.{f}", i + 1, j + 1);
                visit_record(v, "", i, j, r);
                visit_record(v, "pressure.", i, j, rp);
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
                    visit_u32(v, &name(f), n);
                }
                let mut flag = flag_code(w.flag);
                v.word(&name("flag"), &mut flag);
                w.flag = flag_of(flag);
                visit_option(v, &name("required_force"), &mut w.required_force, |v, f| {
                    visit_f64(v, &name("required_force.value"), f)
                });
                for (k, c) in w.chambers.iter_mut().enumerate() {
                    let name = |f: &'static str| {
                        move || format!("monitor.arm{}.J{}.chamber{}.{f}", i + 1, j + 1, k + 1)
                    };
                    visit_option(v, &name("last"), &mut c.last, |v, p| {
                        visit_f64(v, &name("last.value"), p)
                    });
                    visit_f64(v, &name("used"), &mut c.used);
                    visit_f64(v, &name("increment"), &mut c.increment);
                    visit_f64(v, &name("raw_increment"), &mut c.raw_increment);
                    visit_u32(v, &name("smooth"), &mut c.smooth);
                    visit_f64(v, &name("angle_at_change"), &mut c.angle_at_change);
                    visit_u32(v, &name("still"), &mut c.still);
                    let sensor = [Sensor::PressureA, Sensor::PressureB][k];
                    let mut flag = flag_code(c.flag.map(|cause| (sensor, cause)));
                    v.word(&name("flag"), &mut flag);
                    c.flag = flag_of(flag).map(|(_, cause)| cause);
                }
            }
        }
        if let Some(w) = &mut self.wrists {
            w.visit_bits(v);
        }
        self.valves.visit_bits(v);
    }
}

impl<const ARMS: usize> ValveMonitor<ARMS> {
    /// Visits each valve watch's memory and record as exact bits.
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        for (i, (watches, records)) in self.watch.iter_mut().zip(&mut self.records).enumerate() {
            for (j, (w, r)) in watches.iter_mut().zip(records).enumerate() {
                let name =
                    |f: &'static str| move || format!("monitor.arm{}.J{}.valve.{f}", i + 1, j + 1);
                let record = |f: &str| format!("monitor.arm{}.J{}.valve.{f}", i + 1, j + 1);
                visit_record_named(v, &record, (i, j), r);
                for (f, filter) in [
                    ("force_rate", &mut w.force_rate),
                    ("stroke_rate", &mut w.stroke_rate),
                    ("model_flow", &mut w.model_flow),
                ] {
                    let started = || format!("{}.started", name(f)());
                    visit_f64s(v, &name(f), filter.state_mut());
                    visit_flag(v, &started, filter.started_mut());
                }
                for (f, average) in [("product", &mut w.product), ("energy", &mut w.energy)] {
                    let (y, started) = average.state_mut();
                    visit_f64(v, &name(f), y);
                    visit_flag(v, &|| format!("{}.started", name(f)()), started);
                }
                visit_option(v, &name("command"), &mut w.command, |v, u| {
                    visit_f64(v, &name("command.value"), u)
                });
                let sp = &mut w.spool;
                for (f, x) in [
                    ("spool.position", &mut sp.position),
                    ("spool.velocity", &mut sp.velocity),
                    ("spool.reference", &mut sp.reference),
                    ("ratio", &mut w.ratio),
                    ("scale", &mut w.scale),
                ] {
                    visit_f64(v, &name(f), x);
                }
                visit_u32(v, &name("beyond"), &mut w.beyond);
                visit_u32(v, &name("clear"), &mut w.clear);
                let mut held = w.held.is_some();
                visit_flag(v, &name("held"), &mut held);
                let mut e = w.held.unwrap_or(ActuatorEstimates {
                    friction: Default::default(),
                    cylinder: Default::default(),
                    valve: Default::default(),
                });
                visit_f64s(v, &name("held.friction"), e.friction.as_mut_slice());
                visit_f64s(v, &name("held.cylinder"), e.cylinder.as_mut_slice());
                visit_f64s(v, &name("held.valve"), e.valve.as_mut_slice());
                w.held = held.then_some(e);
            }
        }
    }
}

impl WristMonitor {
    /// Visits its memory and records as exact bits.
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        let watch = &mut self.watch;
        for i in 0..2 {
            let name = |f: &'static str| move || format!("monitor.wrist{}.{f}", i + 1);
            let record = |f: &str| format!("monitor.wrist{}.{f}", i + 1);
            visit_record_named(v, &record, (i, DOF), &mut self.records[i]);
            visit_option(v, &name("last"), &mut watch.last, |v, last| {
                visit_f64s(v, &name("last.wrench"), last[i].as_mut_slice())
            });
            visit_u32(v, &name("still"), &mut watch.still[i]);
            visit_u32(v, &name("moving"), &mut watch.moving[i]);
            visit_flag(v, &name("flagged"), &mut watch.flagged[i]);
            visit_f64s(v, &name("used"), watch.used[i].as_mut_slice());
        }
        visit_f64s(v, &|| "monitor.wrists.net".into(), watch.net.as_mut_slice());
        visit_flag(v, &|| "monitor.wrists.held".into(), &mut self.held);
    }
}

/// Whether `sensor` is a chamber pressure's transducer (its record is the joint's second).
fn is_pressure(sensor: Sensor) -> bool {
    matches!(sensor, Sensor::PressureA | Sensor::PressureB)
}

/// A count of periods as one word.
fn visit_u32(v: &mut dyn BitsVisitor, name: &dyn Fn() -> String, n: &mut u32) {
    let mut word = u64::from(*n);
    v.word(name, &mut word);
    *n = word as u32;
}

/// Visits one record of arm `i`'s joint `j`, its names after `prefix`.
fn visit_record(v: &mut dyn BitsVisitor, prefix: &str, i: usize, j: usize, r: &mut JointRecord) {
    let name = |f: &str| format!("monitor.arm{}.J{}.{prefix}{f}", i + 1, j + 1);
    visit_record_named(v, &name, (i, j), r);
}

/// Visits a record of (arm, joint) `at`, each field named by `name`.
fn visit_record_named(
    v: &mut dyn BitsVisitor,
    name: &dyn Fn(&str) -> String,
    at: (usize, usize),
    r: &mut JointRecord,
) {
    let n = |f: &'static str| move || name(f);
    visit_option(v, &n("first"), &mut r.first, |v, (t, e)| {
        visit_f64(v, &n("first.time"), t);
        visit_f64(v, &n("first.disagreement"), &mut e.disagreement);
        let mut flag = flag_code(Some((e.sensor, e.cause.unwrap_or(Cause::Departed))));
        v.word(&n("first.flag"), &mut flag);
        let (sensor, cause) = flag_of(flag).unwrap_or((Sensor::Encoder, Cause::Departed));
        (e.arm, e.joint, e.sensor, e.cause) = (at.0, at.1, sensor, Some(cause));
    });
    visit_option(v, &n("cleared"), &mut r.cleared, |v, t| {
        visit_f64(v, &n("cleared.time"), t)
    });
    visit_count(v, &n("raised"), &mut r.raised);
}

/// What a monitor holds of a controller `T`: its arms' states and θ̂_O where it has one.
type Estimates<T, const ARMS: usize> =
    fn(&mut T) -> (&mut [ArmControllerState; ARMS], Option<&mut Parameters>);

/// One period of a controller `target` at `t` on the sensors' readings `m`, through `monitor`
/// when there is one: `tick` sees the readings it passed or replaced, and the estimates the
/// period adapted from a replaced one are put back in the arms' states `states` reaches.
fn monitored<T: ?Sized, R, const ARMS: usize>(
    monitor: Option<&mut RunMonitor<ARMS>>,
    t: f64,
    m: &[ArmMeasurements; ARMS],
    target: &mut T,
    states: Estimates<T, ARMS>,
    tick: impl FnOnce(&mut T, &[ArmMeasurements; ARMS]) -> R,
    arm_ticks: impl Fn(&R) -> [&ArmTick; ARMS],
) -> R {
    let Some(monitor) = monitor else {
        return tick(target, m);
    };
    let mut used = *m;
    monitor.check(t, &mut used);
    let before = monitor.any_held().then(|| {
        let (arms, object) = states(target);
        (*arms, object.copied())
    });
    let out = tick(target, &used);
    if let Some(before) = before {
        monitor.hold(&before, states(target));
    }
    monitor.valves(t, &used, states(target).0, arm_ticks(&out));
    monitor.required_forces(arm_ticks(&out));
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
        |c| c.estimates(),
        move |c, m| {
            c.tick_into(m, desired, out);
            out
        },
        |out| [&out.arms[0], &out.arms[1]],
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
        |s| (std::array::from_mut(s), None),
        |s, [m]| controller.tick(s, m, command, tip),
        |out| [out],
    )
}

/// The (sensor, cause) pairs a flag can be, in the order of its word ([`flag_code`]).
const FLAGS: [(Sensor, Cause); 9] = [
    (Sensor::Encoder, Cause::Frozen),
    (Sensor::Encoder, Cause::Departed),
    (Sensor::Stroke, Cause::Frozen),
    (Sensor::Stroke, Cause::Departed),
    (Sensor::PressureA, Cause::Frozen),
    (Sensor::PressureA, Cause::Departed),
    (Sensor::PressureB, Cause::Frozen),
    (Sensor::PressureB, Cause::Departed),
    (Sensor::Wrist, Cause::Frozen),
];

/// A flag as one word for the saved state: 0 none, 1–9 (sensor, cause) in [`FLAGS`]' order.
fn flag_code(flag: Option<(Sensor, Cause)>) -> u64 {
    flag.and_then(|f| FLAGS.iter().position(|&g| g == f))
        .map_or(0, |k| k as u64 + 1)
}

/// The flag of a word of [`flag_code`].
fn flag_of(code: u64) -> Option<(Sensor, Cause)> {
    (code as usize)
        .checked_sub(1)
        .and_then(|k| FLAGS.get(k))
        .copied()
}
