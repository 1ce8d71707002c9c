//! The controllers a scenario can name, in one registry ([`REGISTRY`]): the single arm's VDC
//! (`vdc`, which runs its own loop) and the dual-arm controllers behind one contract
//! ([`Controller`]). A new dual-arm controller is one file in this folder, its `mod` line and its
//! line in `REGISTRY` below.
//!
//! A dual-arm controller here is a machine's controller (a [`DualArmController`] of
//! `dualarm-vdc-core`, built from the machine's description and the scenario's gains alone) plus
//! what a simulated run records of it: the log channels and the metrics it declares.

mod cmc;
mod pc;
mod vdc;

use crate::ScenarioError;
use crate::log::{Channel, ChannelSpec, Log};
use crate::metrics::{MetricSpec, Metrics};
use crate::setup::Setup;
use crate::snapshot::StateVisitor;
use dualarm_model::bits::BitsVisitor;
use dualarm_model::machine::ArmSetup;
use dualarm_model::{ArmMeasurements, Pose};
use dualarm_plant::model::PlantModel;
use dualarm_vdc_core::dual_arm::{DualArmController, DualTick};
use dualarm_vdc_core::gains::ControllerSpec;
use dualarm_vdc_core::nominal::GainsError;
use dualarm_vdc_core::object_controller::ObjectDesired;

/// What a controller is built from: the machine's description, the scenario's gains, and the
/// first sensor readings. Never the plant's state.
#[derive(Clone, Copy, Debug)]
pub struct ControllerSetup<'a> {
    /// Arm 1 (left) and arm 2 (right) with their actuators, as the scenario describes them.
    pub arms: &'a [ArmSetup; 2],
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
    /// The scenario's `[controller]` table.
    pub gains: &'a ControllerSpec,
    /// The controller's own table `[controller.<name>]`, if the scenario has one.
    pub own_table: Option<&'a toml::Table>,
    /// Control period (s).
    pub dt: f64,
    /// Both arms' first readings.
    pub first: [ArmMeasurements; 2],
}

/// What a scenario tells its controllers about the machine: both arms with their actuators, the
/// grasps and the control period. Built from the scenario alone, never from a plant.
#[derive(Clone, Debug)]
pub struct ControlledMachine {
    /// Arm 1 (left) and arm 2 (right).
    pub arms: [ArmSetup; 2],
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
    /// Control period (s).
    pub dt: f64,
}

impl ControlledMachine {
    /// The machine of a set-up (its arms, grasps and period; the object's inertial parameters
    /// stay behind).
    pub fn of(setup: &Setup) -> Self {
        let model: &PlantModel = setup.plant();
        Self {
            grasp: [model.object.grasp_left, model.object.grasp_right],
            dt: model.settings.control_period,
            arms: model.arms.clone(),
        }
    }

    /// The set-up of a controller with `gains`, started from the readings `first`.
    pub fn setup<'a>(
        &'a self,
        gains: &'a ControllerSpec,
        own_table: Option<&'a toml::Table>,
        first: [ArmMeasurements; 2],
    ) -> ControllerSetup<'a> {
        ControllerSetup {
            arms: &self.arms,
            grasp: self.grasp,
            gains,
            own_table,
            dt: self.dt,
            first,
        }
    }
}

/// Facts of a run that a controller's metrics may use besides its log.
#[derive(Clone, Copy, Debug)]
pub struct RunFacts {
    /// The scenario's duration (s).
    pub duration: f64,
    /// Whether every tick of it ran.
    pub finished: bool,
    /// The object's true mass (kg), to score an estimate against.
    pub object_mass: f64,
}

/// A dual-arm controller in a simulated run.
pub trait Controller: Send + Sync {
    /// The machine's controller: one period, readings in, valve commands out; no allocation.
    fn control(&mut self) -> &mut dyn DualArmController;

    /// Writes this tick's values of its channels (after [`DualArmController::tick`]); `channels`
    /// are the handles of its [`ControllerEntry::channels`], in their order.
    fn log(&self, channels: &[Channel], log: &mut Log);

    /// Takes this tick's pending row of its channels (at `t` s) into its metrics, before the
    /// log keeps or drops the row, so that the metrics cover every tick; no allocation.
    fn observe(&mut self, channels: &[Channel], log: &Log, t: f64, run: &RunFacts);

    /// Records its metrics (those of its [`ControllerEntry::metrics`]) from what it observed.
    fn metrics(&self, run: &RunFacts, out: &mut Metrics);

    /// What went wrong without stopping the run (an estimate resting on a bound), one sentence
    /// each.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }

    /// A copy of it in its current state, the metric accumulators among it (a run's snapshot
    /// holds one).
    fn boxed_clone(&self) -> Box<dyn Controller>;

    /// Visits its continuous states ([`crate::snapshot`]'s names, without the registry name
    /// the run prefixes): filters' outputs, estimates, integrators, the IK's reference.
    fn states(&self, v: &mut dyn StateVisitor);

    /// Writes its continuous states, visited in the order of [`Controller::states`].
    fn set_states(&mut self, v: &mut dyn StateVisitor);

    /// Visits its whole state as exact bits ([`crate::snapshot::Snapshot::bits`]): the
    /// controller's memory and the metric accumulators it keeps.
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor);

    /// One period (the machine's controller's tick).
    fn tick(&mut self, m: &[ArmMeasurements; 2], desired: &ObjectDesired) -> DualTick {
        self.control().tick(m, desired)
    }
}

/// What a registered controller's runs are.
#[derive(Clone, Copy)]
pub enum Runs {
    /// A dual-arm controller over any environment (`DualArmRun`), built from its set-up and
    /// the first readings.
    DualArm(fn(&ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError>),
    /// One arm under its adaptive VDC (`SingleArmRun`, the scenario's `single_arm` table), on
    /// the exact engine.
    SingleArm,
}

/// A registered controller.
pub struct ControllerEntry {
    /// The name a scenario's `controller.kind` (or `--controller`) selects it by.
    pub name: &'static str,
    /// One line for listings.
    pub description: &'static str,
    /// The channels it logs beyond those of its kind of run (all of a single-arm run's).
    pub channels: &'static [&'static ChannelSpec],
    /// The metrics it reports beyond those of its kind of run.
    pub metrics: &'static [&'static MetricSpec],
    /// Checks its own table `[controller.<name>]` when a scenario has one (the error's key is
    /// relative to that table).
    pub check_table: fn(&toml::Table) -> Result<(), GainsError>,
    /// What its runs are.
    pub runs: Runs,
}

impl ControllerEntry {
    /// Whether its runs carry the dual-arm machine.
    pub fn is_dual_arm(&self) -> bool {
        matches!(self.runs, Runs::DualArm(_))
    }
}

impl std::fmt::Debug for ControllerEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerEntry")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// The `check_table` of a controller whose gains all live in the shared tables: its own table
/// must be absent or empty.
pub fn no_own_table(own: &toml::Table) -> Result<(), GainsError> {
    match own.keys().next() {
        None => Ok(()),
        Some(_) => Err(GainsError {
            key: "",
            message: "this controller reads its gains from the shared tables (controller.arm, \
                      controller.filters, controller.adaptation, controller.object, ...), not its own",
        }),
    }
}

/// Every controller a scenario can name: the single arm's first, then the dual-arm ones.
pub const REGISTRY: &[ControllerEntry] = &[vdc::ENTRY, pc::PAPER, pc::ADAPTIVE, cmc::ENTRY];

/// The controller called `name`; the error names `controller.kind` and the known names.
pub fn entry(name: &str) -> Result<&'static ControllerEntry, ScenarioError> {
    REGISTRY.iter().find(|e| e.name == name).ok_or_else(|| {
        let names = |dual: bool| -> Vec<&str> {
            REGISTRY
                .iter()
                .filter(|e| e.is_dual_arm() == dual)
                .map(|e| e.name)
                .collect()
        };
        ScenarioError::new(
            "controller.kind",
            format!(
                "unknown controller {name:?}: {} (one arm) or a dual-arm one ({})",
                names(false).join(", "),
                names(true).join(", ")
            ),
        )
    })
}
