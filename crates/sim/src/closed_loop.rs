//! What every closed-loop run shares: its log, its length, the wall time spent, the failure that
//! stopped it, and advancing it a chunk of ticks at a time.

use crate::controllers::{self, Runs};
use crate::dual_arm_run::DualArmRun;
use crate::error::ScenarioError;
use crate::health::RunError;
use crate::log::{Log, LogLayout};
use crate::metrics::{MetricValue, Metrics};
use crate::setup::Setup;
use crate::single_arm_run::SingleArmRun;
use crate::snapshot::{Snapshot, SnapshotError};
use dualarm_model::COMMAND_RANGE;
use std::time::Instant;

/// The share of saturated valve-ticks above which a run warns.
pub const SATURATION_WARNING: f64 = 0.01;

/// The warning a run's valve saturation deserves, if any.
pub(crate) fn saturation_warning(metrics: Option<&Metrics>) -> Option<String> {
    let MetricValue::Number(share) = metrics?.get("valve_saturation_fraction")? else {
        return None;
    };
    (share > SATURATION_WARNING).then(|| {
        format!(
            "the valves saturated in {:.1} % of the valve-ticks (more than {:.0} %): the \
             commands asked for more flow than the valves give, and the tracking shows it",
            100.0 * share,
            100.0 * SATURATION_WARNING
        )
    })
}

/// The bounds an adaptation clips one logged estimate channel to, shaped as the channel.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimateBounds {
    /// The channel of the estimates.
    pub name: &'static str,
    /// The lower bounds, entry by entry.
    pub lower: Vec<f64>,
    /// The upper bounds.
    pub upper: Vec<f64>,
}

/// The bookkeeping of a run.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// The log: one row per tick run, or per `log.every` ticks and the last.
    pub log: Log,
    /// Ticks of the whole run.
    pub ticks: usize,
    /// Wall-clock time spent advancing (s).
    pub wall_s: f64,
    /// The failure that stopped the run (a plant failure, or one of the watch's fatal checks).
    pub error: Option<RunError>,
}

impl RunRecord {
    /// A record for a run of `duration` seconds at `control_period`, the log's channels `layout`
    /// preallocated for the rows it keeps: every `every`-th tick's and the last.
    pub fn new(
        layout: LogLayout,
        duration: f64,
        control_period: f64,
        every: usize,
    ) -> Result<Self, ScenarioError> {
        let ticks = (duration / control_period).round();
        if ticks < 1.0 {
            return Err(ScenarioError::new(
                "trajectory.duration",
                format!(
                    "must last at least one control period ({control_period} s), got {duration} s"
                ),
            ));
        }
        let ticks = ticks as usize;
        let width = layout.width();
        let rows = Log::kept_rows(ticks, every.max(1));
        let log = Log::decimated(layout, ticks, every).ok_or_else(|| {
            ScenarioError::new(
                "trajectory.duration",
                format!(
                    "{duration} s is {ticks} ticks, whose log of {rows} rows needs {:.3e} bytes: \
                     more than can be allocated (log.every keeps fewer)",
                    8.0 * rows as f64 * width as f64
                ),
            )
        })?;
        Ok(Self {
            log,
            ticks,
            wall_s: 0.0,
            error: None,
        })
    }

    /// A copy without the log's rows ([`Log::without_rows`]): what a snapshot keeps.
    pub fn without_rows(&self) -> Self {
        Self {
            log: self.log.without_rows(),
            ticks: self.ticks,
            wall_s: self.wall_s,
            error: self.error.clone(),
        }
    }

    /// Becomes `frozen` (a [`RunRecord::without_rows`]) but keeps the log's rows up to its tick
    /// ([`Log::rewind`]) and this record's wall time, which counts time spent, not the run's
    /// state. Unchanged, and an error, when `frozen` is of a log with other channels.
    pub(crate) fn rewind(&mut self, frozen: &RunRecord) -> Result<(), SnapshotError> {
        self.log.rewind(&frozen.log).ok_or(SnapshotError::OtherRun(
            "its log has other channels, another log.every or another length",
        ))?;
        self.ticks = frozen.ticks;
        self.error = frozen.error.clone();
        Ok(())
    }
}

/// What the valves receive instead of the controller's commands, or on top of them: the input
/// a linearisation's B perturbs, a learning agent's residual. The log shows the controller's
/// commands; the valves get the override's.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ValveOverride {
    /// The controller's commands, as in every run.
    #[default]
    Controller,
    /// These added to the controller's commands before the valves' clip to ±1 (arm by arm,
    /// joint by joint): a residual. An entry exactly zero leaves its command untouched, bit for
    /// bit.
    Offset(Vec<f64>),
    /// These commands (clipped to ±1), the controller's discarded: it still runs, its states
    /// move on, but the valves do not hear it.
    Hold(Vec<f64>),
}

impl ValveOverride {
    /// Checks the override against a run of `valves` valves (the error names `field`).
    pub fn check(&self, valves: usize, field: &str) -> Result<(), ScenarioError> {
        let values = match self {
            Self::Controller => return Ok(()),
            Self::Offset(v) | Self::Hold(v) => v,
        };
        if values.len() != valves {
            return Err(ScenarioError::new(
                field,
                format!(
                    "must have the run's {valves} valve commands (arm by arm), got {}",
                    values.len()
                ),
            ));
        }
        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
            return Err(ScenarioError::new(
                field,
                format!("must be finite, got {x}"),
            ));
        }
        Ok(())
    }

    /// Applies the override to the commands the controller gave the valves (`commands`, clipped
    /// to ±1) from its `unsaturated` ones, both flattened arm by arm.
    pub fn apply(&self, commands: &mut [f64], unsaturated: &[f64]) {
        match self {
            Self::Controller => {}
            Self::Offset(d) => {
                for ((u, d), raw) in commands.iter_mut().zip(d).zip(unsaturated) {
                    if *d != 0.0 {
                        *u = (raw + d).clamp(-COMMAND_RANGE, COMMAND_RANGE);
                    }
                }
            }
            Self::Hold(h) => {
                for (u, h) in commands.iter_mut().zip(h) {
                    *u = h.clamp(-COMMAND_RANGE, COMMAND_RANGE);
                }
            }
        }
    }
}

/// A run the closed loop advances one control period at a time.
pub trait ClosedLoop: Send {
    /// One control period: sensors, controller, log row, the watch's checks, plant step.
    fn tick(&mut self) -> Result<(), RunError>;

    /// The run's bookkeeping.
    fn record(&self) -> &RunRecord;

    /// The run's bookkeeping, to update.
    fn record_mut(&mut self) -> &mut RunRecord;

    /// The controller's name (`vdc`, or a name of the dual-arm registry).
    fn controller_name(&self) -> &'static str;

    /// The true mass of what the controller estimates: the payload (vdc) or the object (kg).
    fn true_mass(&self) -> f64;

    /// Simulated time at the start of the next tick (s).
    fn time(&self) -> f64;

    /// The metrics of the ticks run so far; `None` before the first tick.
    fn metrics(&self) -> Option<Metrics>;

    /// Everything that decides the run's future, without copying the log's rows
    /// ([`crate::snapshot`]).
    fn snapshot(&self) -> Snapshot;

    /// Sets the run to `snapshot` (one of this run, or of a run of the same scenario and
    /// controller): every part of it, so that it continues bit for bit as the run did from the
    /// snapshot's tick. The log keeps its rows up to that tick and drops those kept after it,
    /// so that the finished run's log and metrics are the uninterrupted run's; a log cleared
    /// after the snapshot (streamed) holds no row, its counts at the snapshot's. The wall time
    /// counts on. An error, changing nothing, for a snapshot of another kind of run.
    fn restore(&mut self, snapshot: &Snapshot) -> Result<(), SnapshotError>;

    /// Sets what the valves receive from the next tick on ([`ValveOverride`]); checked against
    /// the run's valves. A snapshot keeps the run's override, and a restore sets it back.
    fn set_valve_override(&mut self, valves: ValveOverride) -> Result<(), ScenarioError>;

    /// What a learning agent sees of the run now ([`crate::agent`]); `None` for a run that
    /// offers no view (the single arm's).
    fn agent_view(&self) -> Option<crate::agent::AgentView> {
        None
    }

    /// The bounds its adaptations clip the logged estimates to (none by default: the dual-arm
    /// runs log no bounded estimate channel).
    fn estimate_bounds(&self) -> Vec<EstimateBounds> {
        Vec::new()
    }

    /// What went wrong without stopping the run, one sentence each: the valves saturated in more
    /// than [`SATURATION_WARNING`] of the valve-ticks, an adapted estimate resting on a bound.
    fn warnings(&self) -> Vec<String> {
        saturation_warning(self.metrics().as_ref())
            .into_iter()
            .collect()
    }

    /// Runs up to `n` more ticks; stops early at the end or at a failure (kept in
    /// [`ClosedLoop::error`]; the log keeps the ticks before it). Returns the ticks run.
    fn advance(&mut self, n: usize) -> usize {
        let begin = Instant::now();
        let mut done = 0;
        while done < n && !self.finished() && self.error().is_none() {
            if let Err(e) = self.tick() {
                self.record_mut().error = Some(e);
                break;
            }
            done += 1;
        }
        self.record_mut().wall_s += begin.elapsed().as_secs_f64();
        done
    }

    /// The log so far.
    fn log(&self) -> &Log {
        &self.record().log
    }

    /// Whether every tick of the scenario's duration has run.
    fn finished(&self) -> bool {
        self.log().ticks() >= self.record().ticks
    }

    /// Ticks of the whole run.
    fn total_ticks(&self) -> usize {
        self.record().ticks
    }

    /// The failure that stopped the run, if any.
    fn error(&self) -> Option<&RunError> {
        self.record().error.as_ref()
    }

    /// Wall-clock time spent in [`ClosedLoop::advance`] (s).
    fn wall_s(&self) -> f64 {
        self.record().wall_s
    }
}

/// The run of `setup` under the controller `kind` (the scenario's `controller.kind` when
/// `None`): the single-arm loop or the dual-arm one, as its registry entry says.
pub fn run(setup: &Setup, kind: Option<&str>) -> Result<Box<dyn ClosedLoop + Sync>, ScenarioError> {
    let entry = match kind {
        Some(name) => controllers::entry(name)?,
        None => setup.controller(),
    };
    Ok(match entry.runs {
        Runs::SingleArm => Box::new(SingleArmRun::new(setup)?),
        Runs::DualArm(_) => Box::new(DualArmRun::new(setup, Some(entry.name))?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::{Channel, ChannelSpec};
    use dualarm_plant::error::PlantError;

    const TIME: ChannelSpec = ChannelSpec {
        name: "time",
        shape: &[1],
        unit: "s",
        description: "test",
    };

    fn time_only() -> (LogLayout, Channel) {
        let mut layout = LogLayout::new();
        let time = layout.add(&TIME);
        (layout, time)
    }

    /// A loop whose plant fails in the period after `fail_at` rows, as a real tick does: the row
    /// of that period is logged before the plant step that fails.
    struct Failing {
        record: RunRecord,
        time: Channel,
        fail_at: usize,
    }

    impl ClosedLoop for Failing {
        fn tick(&mut self) -> Result<(), RunError> {
            let row = self.record.log.rows();
            self.record.log.push(self.time, &[row as f64]);
            self.record.log.end_row();
            if row == self.fail_at {
                Err(RunError::plant(row as f64, PlantError::NonFinite))
            } else {
                Ok(())
            }
        }
        fn record(&self) -> &RunRecord {
            &self.record
        }
        fn record_mut(&mut self) -> &mut RunRecord {
            &mut self.record
        }
        fn controller_name(&self) -> &'static str {
            "test"
        }
        fn true_mass(&self) -> f64 {
            0.0
        }
        fn time(&self) -> f64 {
            self.record.log.ticks() as f64 * 0.1
        }
        fn metrics(&self) -> Option<Metrics> {
            None
        }
        fn set_valve_override(&mut self, _: ValveOverride) -> Result<(), ScenarioError> {
            unimplemented!("the test loop has no valves")
        }
        fn snapshot(&self) -> Snapshot {
            unimplemented!("the test loop takes no snapshot")
        }
        fn restore(&mut self, _: &Snapshot) -> Result<(), SnapshotError> {
            unimplemented!("the test loop takes no snapshot")
        }
    }

    #[test]
    fn a_plant_failure_stops_the_run_and_keeps_the_log_before_it() {
        let (layout, time) = time_only();
        let mut run = Failing {
            record: RunRecord::new(layout, 1.0, 0.1, 1).unwrap(),
            time,
            fail_at: 4,
        };
        assert_eq!(run.total_ticks(), 10);
        assert_eq!(run.advance(3), 3);
        assert_eq!(
            run.advance(10),
            1,
            "the failing period is not counted as run"
        );
        let e = run.error().unwrap();
        assert_eq!((e.quantity, e.time), ("plant state", 4.0));
        assert_eq!(run.advance(10), 0, "a failed run does not go on");
        assert!(!run.finished());
        assert_eq!(run.log().series(time), [0.0, 1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn a_run_shorter_than_one_period_is_refused_naming_the_duration() {
        let e = RunRecord::new(time_only().0, 0.04, 0.1, 1).unwrap_err();
        assert_eq!(e.key, "trajectory.duration");
    }
}
