//! The metrics of a run, each declared once (key, unit, definition): the runs compute them from
//! their logs, and the Python dict, `dualarm.metric_info()` and the tests read the declarations.
//!
//! Rules every run shares:
//! - position error: the components of x_d − x in world axes, from the plant's true pose;
//! - orientation error: the rotation vector of R_d Rᵀ in world axes, in degrees;
//! - each `_max_` value: the maximum over the run of the largest absolute x, y, z component;
//! - each `_rms_` value: the RMS over the run of the Euclidean norm;
//! - valve saturation: the share of (valve, tick) pairs with |command| ≥ 1 before the clip.

use crate::log::{Channel, Log};
use dualarm_model::COMMAND_RANGE;
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64};

/// The declaration of one metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricSpec {
    /// The key in `metrics.json` and in the Python dict.
    pub key: &'static str,
    /// Its unit ("1" for a share or a flag).
    pub unit: &'static str,
    /// What it measures, in one or two lines.
    pub definition: &'static str,
}

/// A metric's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MetricValue {
    /// A number in the declared unit.
    Number(f64),
    /// A count of things (estimates, events).
    Count(usize),
    /// A yes/no result.
    Flag(bool),
    /// Not defined for this run (no tick in its window, for instance).
    Missing,
}

/// The metrics of one run, in the order computed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics {
    entries: Vec<(&'static MetricSpec, MetricValue)>,
}

impl Metrics {
    /// Records `value` for `spec`.
    pub fn set(&mut self, spec: &'static MetricSpec, value: MetricValue) {
        self.entries.push((spec, value));
    }

    /// Records a number.
    pub fn number(&mut self, spec: &'static MetricSpec, value: f64) {
        self.set(spec, MetricValue::Number(value));
    }

    /// The value of `key`, if the run reports it.
    pub fn get(&self, key: &str) -> Option<MetricValue> {
        self.entries
            .iter()
            .find(|(s, _)| s.key == key)
            .map(|(_, v)| *v)
    }

    /// The flag `key`; `None` when the run does not report it as a flag.
    pub fn flag(&self, key: &str) -> Option<bool> {
        match self.get(key) {
            Some(MetricValue::Flag(b)) => Some(b),
            _ => None,
        }
    }

    /// Every metric with its declaration.
    pub fn iter(&self) -> impl Iterator<Item = (&'static MetricSpec, MetricValue)> + '_ {
        self.entries.iter().copied()
    }
}

impl std::ops::Index<&str> for Metrics {
    type Output = f64;

    /// The number `key`; panics when the run does not report it as a number (for tests).
    fn index(&self, key: &str) -> &f64 {
        match self.entries.iter().find(|(s, _)| s.key == key) {
            Some((_, MetricValue::Number(x))) => x,
            other => panic!("metric {key}: not a number in this run ({other:?})"),
        }
    }
}

/// Declares a metric once: `declare_metric!(NAME, "key", "unit", "definition");` is a
/// [`MetricSpec`] constant documented by its definition.
macro_rules! declare_metric {
    ($vis:vis $name:ident, $key:literal, $unit:literal, $definition:literal) => {
        #[doc = $definition]
        $vis const $name: $crate::metrics::MetricSpec = $crate::metrics::MetricSpec {
            key: $key,
            unit: $unit,
            definition: $definition,
        };
    };
}
pub(crate) use declare_metric;

declare_metric!(
    pub POSITION_ERROR_MAX,
    "position_error_max_m",
    "m",
    "Largest absolute x, y or z component of the position error over the run."
);
declare_metric!(
    pub POSITION_ERROR_RMS,
    "position_error_rms_m",
    "m",
    "RMS over the run of the position error's Euclidean norm."
);
declare_metric!(
    pub ORIENTATION_ERROR_MAX,
    "orientation_error_max_deg",
    "deg",
    "Largest absolute component of the orientation error's rotation vector over the run."
);
declare_metric!(
    pub ORIENTATION_ERROR_RMS,
    "orientation_error_rms_deg",
    "deg",
    "RMS over the run of the orientation error's norm."
);
declare_metric!(
    pub VALVE_SATURATION,
    "valve_saturation_fraction",
    "1",
    "Share of (valve, tick) pairs whose command reached the valve's range before the clip."
);
declare_metric!(
    pub WALL,
    "wall_s",
    "s",
    "Wall-clock time spent advancing the closed loop (varies from run to run)."
);
declare_metric!(
    pub POSITION_ERROR_STEP_WINDOW_MAX,
    "position_error_step_window_max_m",
    "m",
    "Largest absolute position error component in the half second after the motion starts."
);
declare_metric!(
    pub POSITION_ERROR_MAX_EXCL_STEP,
    "position_error_max_excl_step_m",
    "m",
    "Largest absolute position error component outside that step window."
);

declare_metric!(
    ORIENTATION_ERROR_MAX_EXCL_STEP,
    "orientation_error_max_excl_step_deg",
    "deg",
    "Largest absolute orientation error component outside the step window."
);
declare_metric!(
    POSITION_Z_MEAN_HOLD,
    "position_error_z_mean_hold_m",
    "m",
    "Mean z component of x_d − x over the last second of the hold, before the motion starts (positive: below the path)."
);
declare_metric!(
    POSITION_Z_MEAN_MOTION,
    "position_error_z_mean_motion_m",
    "m",
    "Mean z component of x_d − x from the end of the step window to the end of the run (positive: below the path)."
);

declare_metric!(
    pub PAYLOAD_MASS_FINAL,
    "payload_mass_estimate_final_kg",
    "kg",
    "The payload mass estimate at the end of the run (PC: both arms' half payloads summed)."
);

declare_metric!(
    pub TRUE_MASS,
    "true_mass_kg",
    "kg",
    "The true mass of what the controller estimates: the single arm's payload, or the object."
);

declare_metric!(
    pub ESTIMATES_ON_BOUNDS_FINAL,
    "estimates_on_bounds_final",
    "1",
    "How many of the single arm's adapted estimates (body, friction, cylinder and valve parameters whose bounds differ) rest on a bound of their adaptation at the end of the run."
);

/// The metrics every run reports, in their order.
pub const TRACKING: &[&MetricSpec] = &[
    &POSITION_ERROR_MAX,
    &POSITION_ERROR_RMS,
    &ORIENTATION_ERROR_MAX,
    &ORIENTATION_ERROR_RMS,
    &VALVE_SATURATION,
    &WALL,
    &POSITION_ERROR_STEP_WINDOW_MAX,
    &POSITION_ERROR_MAX_EXCL_STEP,
    &ORIENTATION_ERROR_MAX_EXCL_STEP,
    &POSITION_Z_MEAN_HOLD,
    &POSITION_Z_MEAN_MOTION,
];

fn max_abs(row: &[f64]) -> f64 {
    row.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

fn norm_squared(row: &[f64]) -> f64 {
    row.iter().map(|v| v * v).sum()
}

/// The step window of a path whose motion starts at `motion_start` (s): the half second after
/// it, [start, start + 0.5), where the velocity step's transient sits.
pub fn step_window(motion_start: f64) -> (f64, f64) {
    (motion_start, motion_start + 0.5)
}

/// The channels the tracking metrics read.
#[derive(Clone, Copy, Debug)]
pub struct TrackingChannels {
    /// Time (s).
    pub time: Channel,
    /// Position error, 3 components (m).
    pub position_error: Channel,
    /// Orientation error, 3 components (deg).
    pub orientation_error: Channel,
    /// Valve commands before the clip.
    pub unsaturated_commands: Channel,
}

/// The [`TRACKING`] metrics, accumulated tick by tick from the log's pending rows, so that they
/// cover every tick whatever rows the log keeps.
#[derive(Clone, Debug)]
pub struct Tracking {
    channels: TrackingChannels,
    window: (f64, f64),
    ticks: usize,
    max: f64,
    step_max: f64,
    other_max: f64,
    rot_max: f64,
    rot_other_max: f64,
    p2: f64,
    r2: f64,
    /// Sums and counts of the z error over the hold's last second and after the step window.
    hold: (f64, usize),
    motion: (f64, usize),
    saturated: usize,
    valves: usize,
}

impl Tracking {
    /// Metrics of `channels`, the step window being [`window.0`, `window.1`) s.
    pub fn new(channels: TrackingChannels, window: (f64, f64)) -> Self {
        Self {
            channels,
            window,
            ticks: 0,
            max: 0.0,
            step_max: 0.0,
            other_max: 0.0,
            rot_max: 0.0,
            rot_other_max: 0.0,
            p2: 0.0,
            r2: 0.0,
            hold: (0.0, 0),
            motion: (0.0, 0),
            saturated: 0,
            valves: 0,
        }
    }

    /// Visits the accumulators as exact bits ([`crate::snapshot::Snapshot::bits`]).
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        visit_count(v, &|| "tracking.ticks".into(), &mut self.ticks);
        for (name, x) in [
            ("max", &mut self.max),
            ("step_max", &mut self.step_max),
            ("other_max", &mut self.other_max),
            ("rot_max", &mut self.rot_max),
            ("rot_other_max", &mut self.rot_other_max),
            ("p2", &mut self.p2),
            ("r2", &mut self.r2),
            ("hold.sum", &mut self.hold.0),
            ("motion.sum", &mut self.motion.0),
        ] {
            visit_f64(v, &|| format!("tracking.{name}"), x);
        }
        for (name, n) in [
            ("hold.ticks", &mut self.hold.1),
            ("motion.ticks", &mut self.motion.1),
            ("saturated", &mut self.saturated),
            ("valves", &mut self.valves),
        ] {
            visit_count(v, &|| format!("tracking.{name}"), n);
        }
    }

    /// Takes in the log's pending row.
    pub fn observe(&mut self, log: &Log) {
        let ch = &self.channels;
        let (t, p, r) = (
            log.pending(ch.time)[0],
            log.pending(ch.position_error),
            log.pending(ch.orientation_error),
        );
        let window = self.window;
        let e = max_abs(p);
        self.max = self.max.max(e);
        if t >= window.0 && t < window.1 {
            self.step_max = self.step_max.max(e);
        } else {
            self.other_max = self.other_max.max(e);
            self.rot_other_max = self.rot_other_max.max(max_abs(r));
        }
        if t >= window.0 - 1.0 && t < window.0 {
            self.hold = (self.hold.0 + p[2], self.hold.1 + 1);
        } else if t >= window.1 {
            self.motion = (self.motion.0 + p[2], self.motion.1 + 1);
        }
        self.rot_max = self.rot_max.max(max_abs(r));
        self.p2 += norm_squared(p);
        self.r2 += norm_squared(r);
        let valves = log.pending(ch.unsaturated_commands);
        self.saturated += valves.iter().filter(|u| u.abs() >= COMMAND_RANGE).count();
        self.valves += valves.len();
        self.ticks += 1;
    }

    /// Records the metrics into `out` (`wall_s` the run's wall time); false (nothing recorded)
    /// before the first tick.
    pub fn write(&self, wall_s: f64, out: &mut Metrics) -> bool {
        let n = self.ticks;
        if n == 0 {
            return false;
        }
        out.number(&POSITION_ERROR_MAX, self.max);
        out.number(&POSITION_ERROR_RMS, (self.p2 / n as f64).sqrt());
        out.number(&ORIENTATION_ERROR_MAX, self.rot_max);
        out.number(&ORIENTATION_ERROR_RMS, (self.r2 / n as f64).sqrt());
        out.number(
            &VALVE_SATURATION,
            self.saturated as f64 / self.valves as f64,
        );
        out.number(&WALL, wall_s);
        out.number(&POSITION_ERROR_STEP_WINDOW_MAX, self.step_max);
        out.number(&POSITION_ERROR_MAX_EXCL_STEP, self.other_max);
        out.number(&ORIENTATION_ERROR_MAX_EXCL_STEP, self.rot_other_max);
        let mean = |(sum, n): (f64, usize)| match n {
            0 => MetricValue::Missing,
            _ => MetricValue::Number(sum / n as f64),
        };
        out.set(&POSITION_Z_MEAN_HOLD, mean(self.hold));
        out.set(&POSITION_Z_MEAN_MOTION, mean(self.motion));
        true
    }
}
