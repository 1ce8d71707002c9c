//! The closed loop of the dual-arm experiment: any environment under any registered controller.
//!
//! Per control period: read the sensors, run the controller, log, hold the commands over one
//! period. The controller sees only the measurements; the log's errors, grasp wrenches and
//! internal wrenches come from the environment's truth.

use crate::ScenarioError;
use crate::clearance::ClearanceWatch;
use crate::closed_loop::{ClosedLoop, RunRecord, ValveOverride};
use crate::controllers::{self, ControlledMachine, Controller, RunFacts, Runs};
use crate::health::{RunError, Watch, finite_commands};
use crate::log::{Channel, LogLayout};
use crate::metrics::{Metrics, Tracking, TrackingChannels, step_window};
use crate::sensor_monitor::{self, RunMonitor};
use crate::setup::Setup;
use crate::setup::plant::environment;
use crate::trajectory::Path;
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64};
use dualarm_model::internal_force::{Weight, internal_wrench, net_wrench, optimal_internal_map};
use dualarm_model::spatial::{quaternion_wxyz, rotation_vector};
use dualarm_model::{DOF, Pose};
use dualarm_plant::environment::Environment;
use dualarm_plant::model::Grasp;
use dualarm_vdc_core::dual_arm::DualTick;
use nalgebra::{Matrix6, SVector};

mod agent;
mod snapshot;

crate::log::declare_channels! {
    time = crate::log::shared::TIME;
    desired_object_position: "desired_object_position", [3], "m", "x_d: the desired position of {O}, world axes.";
    desired_object_quaternion: "desired_object_quaternion", [4], "1", "The desired orientation of {O}, quaternion (w, x, y, z).";
    object_position: "object_position", [3], "m", "The true position of {O}, world axes.";
    object_quaternion: "object_quaternion", [4], "1", "The true orientation of {O}, quaternion (w, x, y, z).";
    estimated_object_position: "estimated_object_position", [3], "m", "The controller's estimate of {O}'s position from both arms' kinematics.";
    estimated_object_quaternion: "estimated_object_quaternion", [4], "1", "The controller's estimate of {O}'s orientation (w, x, y, z).";
    estimate_disagreement: "estimate_disagreement", [2], "m, rad", "Distance and angle between the two arms' estimates of {O}.";
    position_error = crate::log::shared::POSITION_ERROR;
    orientation_error = crate::log::shared::ORIENTATION_ERROR;
    true_grasp_wrenches: "true_grasp_wrenches", [2, 6], "N, N·m", "^{Ti}F from the environment's truth: the wrench arm i applies to the object at {Ti}, {Ti} axes, [f; m].";
    measured_wrist_wrenches: "measured_wrist_wrenches", [2, 6], "N, N·m", "The wrist sensors' readings of ^{Ti}F (noise and bias included), as the controller sees them.";
    eta: "eta", [6], "N, N·m", "η of eq. (12) from the true grasp wrenches, {O} axes.";
    eta_opt: "eta_opt", [6], "N, N·m", "η_opt of eq. (26) for the true net wrench: the minimum-contact internal wrench.";
    internal_wrench_excess: "internal_wrench_excess", [6], "N, N·m", "η − η_opt: the internal wrench beyond the minimum-contact share (Table II's internal force and moment).";
    eta_desired: "eta_desired", [6], "N, N·m", "η_d of eq. (27) (zeros for controllers without an object loop).";
    eta_filtered: "eta_filtered", [6], "N, N·m", "η̃ of eq. (19), from the wrist sensors.";
    eta_desired_filtered: "eta_desired_filtered", [6], "N, N·m", "η̃_d of eq. (18).";
    joint_angles = crate::log::shared::two_arms::JOINT_ANGLES;
    desired_joint_angles = crate::log::shared::two_arms::DESIRED_JOINT_ANGLES;
    strokes = crate::log::shared::two_arms::STROKES;
    pressures = crate::log::shared::two_arms::PRESSURES;
    valve_commands = crate::log::shared::two_arms::VALVE_COMMANDS;
    valve_commands_unsaturated = crate::log::shared::two_arms::VALVE_COMMANDS_UNSATURATED;
    reference_residual = crate::log::shared::two_arms::REFERENCE_RESIDUAL;
    object_twist: "object_twist", [6], "m/s, rad/s", "The true twist ^O V of {O}, {O} axes, [v; ω].";
}

/// The contact channels, logged only by a scenario with supports.
pub mod contact {
    crate::log::declare_channels! {
        support_forces: "support_forces", [2], "N", "The supports' normal and friction forces on the object, each summed over the contacts, in the period's last engine step.";
        support_gap: "support_gap", [], "m", "Signed distance from the object to the nearest support: negative while they overlap.";
    }
}

/// The metrics every dual-arm run reports beyond the tracking metrics.
pub mod metric {
    use crate::metrics::MetricSpec;

    crate::metrics::declare_metric!(
        pub INTERNAL_FORCE_MAX,
        "internal_force_max_n",
        "N",
        "Largest absolute force component of η − η_opt over the run (Table II's internal force)."
    );
    crate::metrics::declare_metric!(
        pub INTERNAL_MOMENT_MAX,
        "internal_moment_max_nm",
        "N·m",
        "Largest absolute moment component of η − η_opt (Table II's internal moment)."
    );
    crate::metrics::declare_metric!(
        pub INTERNAL_FORCE_MAX_EXCL_STEP,
        "internal_force_max_excl_step_n",
        "N",
        "Largest absolute force component of η − η_opt outside the step window."
    );
    crate::metrics::declare_metric!(
        pub INTERNAL_MOMENT_MAX_EXCL_STEP,
        "internal_moment_max_excl_step_nm",
        "N·m",
        "Largest absolute moment component of η − η_opt outside the step window."
    );
    crate::metrics::declare_metric!(
        pub INTERNAL_FORCE_RMS,
        "internal_force_rms_n",
        "N",
        "RMS of the norm of η − η_opt's force part."
    );
    crate::metrics::declare_metric!(
        pub INTERNAL_MOMENT_RMS,
        "internal_moment_rms_nm",
        "N·m",
        "RMS of the norm of η − η_opt's moment part."
    );
    crate::metrics::declare_metric!(
        pub ETA_FORCE_MAX,
        "eta_force_max_n",
        "N",
        "Largest absolute force component of η (eq. 12 literally)."
    );
    crate::metrics::declare_metric!(
        pub ETA_MOMENT_MAX,
        "eta_moment_max_nm",
        "N·m",
        "Largest absolute moment component of η."
    );
    crate::metrics::declare_metric!(
        pub GRASP_FORCE_MAX,
        "grasp_force_max_n",
        "N",
        "Largest true grasp force magnitude over both arms."
    );
    crate::metrics::declare_metric!(
        pub GRASP_MOMENT_MAX,
        "grasp_moment_max_nm",
        "N·m",
        "Largest true grasp moment magnitude over both arms."
    );
    crate::metrics::declare_metric!(
        pub RAMP_IN,
        "ramp_in_s",
        "s",
        "The ramp of the path's velocity step (0: the paper's step)."
    );

    /// Every one, in the order reported.
    pub const ALL: &[&MetricSpec] = &[
        &INTERNAL_FORCE_MAX,
        &INTERNAL_MOMENT_MAX,
        &INTERNAL_FORCE_MAX_EXCL_STEP,
        &INTERNAL_MOMENT_MAX_EXCL_STEP,
        &INTERNAL_FORCE_RMS,
        &INTERNAL_MOMENT_RMS,
        &ETA_FORCE_MAX,
        &ETA_MOMENT_MAX,
        &GRASP_FORCE_MAX,
        &GRASP_MOMENT_MAX,
        &RAMP_IN,
    ];
}

/// The dual-arm closed loop, advanced a chunk of ticks at a time, over any [`Environment`] (this
/// scenario's engine unless another is given).
pub struct DualArmRun<E = Box<dyn Environment>> {
    plant: E,
    control: Box<dyn Controller>,
    kind: &'static str,
    path: Path,
    duration: f64,
    grasp_u: [Matrix6<f64>; 2],
    /// N of eq. (26) for the scenario's W_η: η_opt = N ^O F*.
    eta_opt_map: Matrix6<f64>,
    object_mass: f64,
    channels: Channels,
    /// The handles of the controller's own channels.
    controller_channels: Vec<Channel>,
    /// The contact channels (forces, gap) of a scenario with supports.
    contact_channels: Option<contact::Channels>,
    clearance: ClearanceWatch,
    watch: Watch,
    /// The step window, and the metrics accumulated over every tick.
    window: (f64, f64),
    tracking: Tracking,
    wrenches: WrenchStats,
    record: RunRecord,
    valves: ValveOverride,
    /// What a learning agent's view needs ([`crate::agent`]); no part of the loop's results.
    agent: agent::AgentParts,
    /// The controller's latest tick, written in place every period.
    last_tick: DualTick,
    /// The sensor monitor and its channels, when the scenario's `monitor.enabled`.
    monitor: Option<(RunMonitor, sensor_monitor::channels::Channels)>,
}

impl DualArmRun {
    /// The run a set-up describes, with the controller `kind` (the scenario's `controller.kind`
    /// when `None`; a dual-arm name of [`controllers::REGISTRY`]) over the engine `plant.engine`
    /// names, at rest at the path's start.
    pub fn new(setup: &Setup, kind: Option<&str>) -> Result<Self, ScenarioError> {
        Self::with_environment(setup, kind, environment(setup)?)
    }
}

impl<E: Environment + Clone + 'static> DualArmRun<E> {
    /// The run a set-up describes over `plant`, which must hold the scenario's arms and object
    /// at rest at the path's start (the controllers start from its first measurements). The
    /// controllers' nominal models come from the set-up, never from the plant.
    pub fn with_environment(
        setup: &Setup,
        kind: Option<&str>,
        plant: E,
    ) -> Result<Self, ScenarioError> {
        let scenario = setup.scenario();
        let s = &scenario.spec;
        let c = &s.controller;
        let entry = match kind {
            Some(name) => controllers::entry(name)?,
            None => setup.controller(),
        };
        let Runs::DualArm(build) = entry.runs else {
            let dual: Vec<&str> = controllers::REGISTRY
                .iter()
                .filter(|e| e.is_dual_arm())
                .map(|e| e.name)
                .collect();
            return Err(ScenarioError::new(
                "controller.kind",
                format!(
                    "{:?} runs one arm (the single-arm-circle scenario); a dual-arm run takes {}",
                    entry.name,
                    dual.join(", ")
                ),
            ));
        };
        if s.single_arm.is_some() {
            // A single-arm scenario run as a dual-arm one would silently drop its one arm's set-up.
            return Err(ScenarioError::new(
                "controller.kind",
                format!(
                    "{:?} is a dual-arm controller, and this scenario describes one arm (its \
                     [single_arm] table): run it with \"vdc\", or a dual-arm scenario (paper) with {:?}",
                    entry.name, entry.name
                ),
            ));
        }
        let model = setup.plant();
        let object_mass = model.object.body.mass;
        let rigid = matches!(model.grasp, Grasp::Rigid);
        let machine = ControlledMachine::of(setup);
        let m = plant.measurements();
        let own_table = scenario.controller_tables.get(entry.name);
        let control = build(&machine.setup(c, own_table, [m.arm(0), m.arm(1)]))
            .map_err(|e| ScenarioError::new(e.key, e.message))?;
        let grasp = machine.grasp;
        let dt = machine.dt;
        let grasp_u = grasp.map(|g| g.u());
        let weight = Weight::from_diagonal(&SVector::<f64, 12>::from(c.object.weight));
        let eta_opt_map =
            optimal_internal_map(&grasp_u[0], &grasp_u[1], &weight).ok_or_else(|| {
                ScenarioError::new(
                    "controller.object.weight",
                    "W_eta must be symmetric positive definite",
                )
            })?;
        let mut layout = LogLayout::new();
        let channels = Channels::of(&layout.add_all(CHANNELS));
        let controller_channels = layout.add_all(entry.channels);
        let contact_channels = (!s.supports.is_empty())
            .then(|| contact::Channels::of(&layout.add_all(contact::CHANNELS)));
        let monitor = RunMonitor::of(setup).map(|m| {
            let c = layout.add_all(sensor_monitor::channels::CHANNELS);
            (m, sensor_monitor::channels::Channels::of(&c))
        });
        let path = setup.path().clone();
        let window = step_window(path.motion_start());
        let tracking = TrackingChannels {
            time: channels.time,
            position_error: channels.position_error,
            orientation_error: channels.orientation_error,
            unsaturated_commands: channels.valve_commands_unsaturated,
        };
        Ok(Self {
            plant,
            control,
            kind: entry.name,
            path,
            window,
            tracking: Tracking::new(tracking, window),
            wrenches: WrenchStats::default(),
            duration: s.trajectory.duration,
            grasp_u,
            eta_opt_map,
            object_mass,
            channels,
            controller_channels,
            contact_channels,
            clearance: ClearanceWatch::new(setup),
            watch: Watch::new(machine.arms.to_vec(), rigid.then_some(grasp), dt),
            record: RunRecord::new(layout, s.trajectory.duration, dt, s.log.every)?,
            valves: ValveOverride::Controller,
            agent: agent::AgentParts::of(setup),
            last_tick: DualTick::default(),
            monitor,
        })
    }

    /// The controller's name.
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// The plant.
    pub fn plant(&self) -> &E {
        &self.plant
    }

    /// The ramp of the path's velocity step (s; 0 keeps the paper's step), for the report.
    pub fn ramp_in_s(&self) -> f64 {
        self.path.ramp_in_s()
    }

    /// The true object mass (kg).
    pub fn object_mass(&self) -> f64 {
        self.object_mass
    }

    /// The sensor monitor, when the scenario's `monitor.enabled`.
    pub fn monitor(&self) -> Option<&RunMonitor> {
        self.monitor.as_ref().map(|(m, _)| m)
    }

    /// The metrics of the ticks run so far (the step window is the half second after the hold;
    /// the controller's own metrics follow the run's); `None` before the first tick.
    pub fn metrics(&self) -> Option<Metrics> {
        let mut out = Metrics::default();
        if !self.tracking.write(self.record.wall_s, &mut out) {
            return None;
        }
        self.wrenches.write(&mut out);
        self.clearance.write(&mut out);
        out.number(&metric::RAMP_IN, self.ramp_in_s());
        self.control.metrics(&self.facts(), &mut out);
        out.number(&crate::metrics::TRUE_MASS, self.object_mass);
        Some(out)
    }

    fn facts(&self) -> RunFacts {
        RunFacts {
            duration: self.duration,
            finished: self.finished(),
            object_mass: self.object_mass,
        }
    }
}

/// Table II's wrench metrics and the grasp wrenches' peaks, accumulated tick by tick from the
/// log's pending rows (so that they cover every tick whatever rows the log keeps).
#[derive(Clone, Copy, Debug, Default)]
struct WrenchStats {
    force_max: f64,
    moment_max: f64,
    force_max_excl_step: f64,
    moment_max_excl_step: f64,
    force_norm2: f64,
    moment_norm2: f64,
    ticks: usize,
    eta_force_max: f64,
    eta_moment_max: f64,
    grasp_force_max: f64,
    grasp_moment_max: f64,
}

impl WrenchStats {
    /// Visits the accumulators as exact bits ([`crate::snapshot::Snapshot::bits`]).
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        for (name, x) in [
            ("force_max", &mut self.force_max),
            ("moment_max", &mut self.moment_max),
            ("force_max_excl_step", &mut self.force_max_excl_step),
            ("moment_max_excl_step", &mut self.moment_max_excl_step),
            ("force_norm2", &mut self.force_norm2),
            ("moment_norm2", &mut self.moment_norm2),
            ("eta_force_max", &mut self.eta_force_max),
            ("eta_moment_max", &mut self.eta_moment_max),
            ("grasp_force_max", &mut self.grasp_force_max),
            ("grasp_moment_max", &mut self.grasp_moment_max),
        ] {
            visit_f64(v, &|| format!("wrenches.{name}"), x);
        }
        visit_count(v, &|| "wrenches.ticks".into(), &mut self.ticks);
    }
}

/// The shared `_max_` rule on the 3-vector at `offset` of a row: its largest absolute component.
fn component_max(row: &[f64], offset: usize) -> f64 {
    row[offset..offset + 3]
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max)
}

/// The Euclidean norm of the 3-vector at `offset` of a row.
fn norm3(row: &[f64], offset: usize) -> f64 {
    row[offset..offset + 3]
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt()
}

impl WrenchStats {
    /// Takes in one tick at `t`: η − η_opt, η and both grasp wrenches; `window` the step window.
    fn observe(&mut self, t: f64, window: (f64, f64), excess: &[f64], eta: &[f64], grasp: &[f64]) {
        let (f, m) = (component_max(excess, 0), component_max(excess, 3));
        self.force_max = self.force_max.max(f);
        self.moment_max = self.moment_max.max(m);
        if t < window.0 || t >= window.1 {
            self.force_max_excl_step = self.force_max_excl_step.max(f);
            self.moment_max_excl_step = self.moment_max_excl_step.max(m);
        }
        let (fn_, mn) = (norm3(excess, 0), norm3(excess, 3));
        self.force_norm2 += fn_ * fn_;
        self.moment_norm2 += mn * mn;
        self.ticks += 1;
        self.eta_force_max = self.eta_force_max.max(component_max(eta, 0));
        self.eta_moment_max = self.eta_moment_max.max(component_max(eta, 3));
        self.grasp_force_max = self
            .grasp_force_max
            .max(norm3(grasp, 0))
            .max(norm3(grasp, 6));
        self.grasp_moment_max = self
            .grasp_moment_max
            .max(norm3(grasp, 3))
            .max(norm3(grasp, 9));
    }

    fn write(&self, out: &mut Metrics) {
        let rms = |sum: f64| (sum / self.ticks as f64).sqrt();
        out.number(&metric::INTERNAL_FORCE_MAX, self.force_max);
        out.number(&metric::INTERNAL_MOMENT_MAX, self.moment_max);
        out.number(
            &metric::INTERNAL_FORCE_MAX_EXCL_STEP,
            self.force_max_excl_step,
        );
        out.number(
            &metric::INTERNAL_MOMENT_MAX_EXCL_STEP,
            self.moment_max_excl_step,
        );
        out.number(&metric::INTERNAL_FORCE_RMS, rms(self.force_norm2));
        out.number(&metric::INTERNAL_MOMENT_RMS, rms(self.moment_norm2));
        out.number(&metric::ETA_FORCE_MAX, self.eta_force_max);
        out.number(&metric::ETA_MOMENT_MAX, self.eta_moment_max);
        out.number(&metric::GRASP_FORCE_MAX, self.grasp_force_max);
        out.number(&metric::GRASP_MOMENT_MAX, self.grasp_moment_max);
    }
}

impl<E: Environment + Clone + 'static> ClosedLoop for DualArmRun<E> {
    fn tick(&mut self) -> Result<(), RunError> {
        let t = self.plant.time();
        let m = self.plant.measurements();
        let ms = [m.arm(0), m.arm(1)];
        self.agent.rates.feed(&m.q);
        let desired = self.path.at(t);
        // The controller sees the readings the monitor passed or replaced; the log keeps the
        // sensors' own.
        sensor_monitor::tick(
            self.monitor.as_mut().map(|(m, _)| m),
            t,
            &ms,
            &desired,
            self.control.control(),
            &mut self.last_tick,
        );
        let out = &self.last_tick;
        let truth = self.plant.truth();
        let object = Pose::new(
            truth.object.orientation.to_rotation_matrix(),
            truth.object.position,
        );
        let dp = desired.position - object.translation;
        let dr =
            rotation_vector(&(desired.rotation * object.rotation.inverse())).map(f64::to_degrees);
        let [f1, f2] = truth.grasp_wrenches;
        let (u1, u2) = (&self.grasp_u[0], &self.grasp_u[1]);
        let eta = internal_wrench(u1, u2, &f1, &f2);
        let net = net_wrench(u1, u2, &f1, &f2);
        let eta_opt = self.eta_opt_map * net;
        let channels = self.channels;
        let facts = self.facts();
        let log = &mut self.record.log;
        log.push(channels.time, &[t]);
        log.push(
            channels.desired_object_position,
            desired.position.as_slice(),
        );
        log.push(
            channels.desired_object_quaternion,
            &quaternion_wxyz(&desired.rotation),
        );
        log.push(channels.object_position, object.translation.as_slice());
        log.push(
            channels.object_quaternion,
            &quaternion_wxyz(&object.rotation),
        );
        log.push(
            channels.estimated_object_position,
            out.object_position.as_slice(),
        );
        log.push(channels.estimated_object_quaternion, &out.object_quaternion);
        log.push(
            channels.estimate_disagreement,
            &[out.disagreement.0, out.disagreement.1],
        );
        log.push(channels.position_error, dp.as_slice());
        log.push(channels.orientation_error, dr.as_slice());
        log.push(channels.true_grasp_wrenches, f1.as_slice());
        log.push(channels.true_grasp_wrenches, f2.as_slice());
        for arm in &ms {
            log.push(channels.measured_wrist_wrenches, arm.wrist.as_slice());
        }
        log.push(channels.eta, eta.as_slice());
        log.push(channels.eta_opt, eta_opt.as_slice());
        log.push(channels.internal_wrench_excess, (eta - eta_opt).as_slice());
        log.push(channels.eta_desired, out.object.eta_desired.as_slice());
        log.push(channels.eta_filtered, out.object.eta_filtered.as_slice());
        log.push(
            channels.eta_desired_filtered,
            out.object.eta_desired_filtered.as_slice(),
        );
        for i in 0..2 {
            log.push(channels.joint_angles, truth.arms[i].q.as_slice());
        }
        for a in &out.arms {
            log.push(channels.desired_joint_angles, a.desired_angles.as_slice());
        }
        for arm in &ms {
            log.push(channels.strokes, &arm.strokes);
        }
        for arm in &ms {
            log.push(channels.pressures, arm.pressures.as_flattened());
        }
        for a in &out.arms {
            log.push(channels.valve_commands, &a.commands);
        }
        for a in &out.arms {
            log.push(channels.valve_commands_unsaturated, &a.commands_unsaturated);
        }
        log.push(
            channels.reference_residual,
            &[
                out.arms[0].reference_residual,
                out.arms[1].reference_residual,
            ],
        );
        log.push(channels.object_twist, truth.object.twist.as_slice());
        if let Some(contact) = self.contact_channels {
            let c = &truth.contact;
            log.push(contact.support_forces, &[c.normal_force, c.friction_force]);
            log.push(contact.support_gap, &[c.gap]);
        }
        if let Some((monitor, c)) = &self.monitor {
            log.push(c.sensor_flags, monitor.flags().as_flattened());
            log.push(c.wrist_flags, &monitor.wrist_flags());
        }
        self.control.log(&self.controller_channels, log);
        self.tracking.observe(log);
        self.wrenches.observe(
            t,
            self.window,
            log.pending(channels.internal_wrench_excess),
            log.pending(channels.eta),
            log.pending(channels.true_grasp_wrenches),
        );
        self.control
            .observe(&self.controller_channels, log, t, &facts);
        log.end_row();
        for (i, arm) in out.arms.iter().enumerate() {
            finite_commands(t, i, &arm.commands_unsaturated)?;
        }
        self.watch.check(t, &truth.arms, Some(&object))?;
        self.clearance
            .observe(t, &[truth.arms[0].q, truth.arms[1].q], &object);
        let mut commands = out.commands();
        let unsaturated = out.arms.map(|a| a.commands_unsaturated);
        self.valves
            .apply(commands.as_flattened_mut(), unsaturated.as_flattened());
        self.agent.applied.copy_from_slice(commands.as_flattened());
        self.plant
            .step(&commands)
            .map_err(|e| RunError::plant(t, e))
    }

    fn set_valve_override(&mut self, valves: ValveOverride) -> Result<(), ScenarioError> {
        valves.check(2 * DOF, "valves")?;
        self.valves = valves;
        Ok(())
    }

    fn record(&self) -> &RunRecord {
        &self.record
    }

    fn record_mut(&mut self) -> &mut RunRecord {
        &mut self.record
    }
    fn controller_name(&self) -> &'static str {
        self.kind
    }

    fn warnings(&self) -> Vec<String> {
        let mut out: Vec<String> = crate::closed_loop::saturation_warning(self.metrics().as_ref())
            .into_iter()
            .collect();
        out.extend(self.control.warnings());
        if let Some((monitor, _)) = &self.monitor {
            out.extend(monitor.warnings());
        }
        out.extend(self.watch.warnings());
        out.extend(self.clearance.warning());
        out
    }

    fn true_mass(&self) -> f64 {
        self.object_mass
    }

    fn time(&self) -> f64 {
        self.plant.time()
    }

    fn metrics(&self) -> Option<Metrics> {
        DualArmRun::metrics(self)
    }

    fn agent_view(&self) -> Option<crate::agent::AgentView> {
        Some(self.view())
    }

    fn snapshot(&self) -> crate::snapshot::Snapshot {
        self.take_snapshot()
    }

    fn restore(
        &mut self,
        snapshot: &crate::snapshot::Snapshot,
    ) -> Result<(), crate::snapshot::SnapshotError> {
        self.restore_snapshot(snapshot)
    }
}

const _: () = assert!(channel::joint_angles.width() == 2 * DOF);
