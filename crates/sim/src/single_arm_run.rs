//! The closed loop of the single-arm experiment (`controller.kind = "vdc"`): the left arm with
//! part of the object welded to its flange, under adaptive VDC, following the left flange's path
//! of the dual-arm experiment (eq. 29 composed with the grasp transform, orientation constant).
//!
//! Per 1 ms tick: read the sensors, run the controller, log, hold the commands over one period.
//! The controller sees only the measurements; the log's errors come from the plant's true pose.
//! The sensor monitor the dual-arm runs have (`[monitor]`) checks the arm's readings first.

use crate::ScenarioError;
use crate::closed_loop::{ClosedLoop, EstimateBounds, RunRecord, ValveOverride};
use crate::dual_arm_run::metric::RAMP_IN;
use crate::health::{RunError, Watch, finite_commands};
use crate::metrics::{
    ESTIMATES_ON_BOUNDS_FINAL, MetricSpec, MetricValue, Metrics, PAYLOAD_MASS_FINAL, TRUE_MASS,
    Tracking, TrackingChannels, step_window,
};
use crate::sensor_monitor::{self, RunMonitor, channels::one_arm as monitor_channels};
use crate::setup::Setup;
use crate::setup::plant::{invalid_start, sensor_model};
use crate::trajectory::Path;
use dualarm_model::arm_model::BODIES;
use dualarm_model::regressor::PARAMETERS;
use dualarm_model::spatial::{quaternion_wxyz, rotation_vector};
use dualarm_model::{DOF, Pose, Twist, Wrench};
use dualarm_plant::single_arm::{ArmEnvironment, SingleArmModel, SingleArmPlant};
use dualarm_vdc_core::arm_controller::{ArmController, ArmControllerState, FlangeCommand};
use dualarm_vdc_core::hydraulic_control::ActuatorEstimates;
use dualarm_vdc_core::nominal::{Payload, arm_controller};

mod snapshot;

crate::log::declare_channels! {
    time = crate::log::shared::TIME;
    desired_flange_position: "desired_flange_position", [3], "m", "The desired flange position, world axes.";
    desired_flange_quaternion: "desired_flange_quaternion", [4], "1", "The desired flange orientation (w, x, y, z).";
    flange_position: "flange_position", [3], "m", "The true flange position, world axes.";
    flange_quaternion: "flange_quaternion", [4], "1", "The true flange orientation (w, x, y, z).";
    position_error = crate::log::shared::POSITION_ERROR;
    orientation_error = crate::log::shared::ORIENTATION_ERROR;
    joint_angles = crate::log::shared::one_arm::JOINT_ANGLES;
    desired_joint_angles = crate::log::shared::one_arm::DESIRED_JOINT_ANGLES;
    strokes = crate::log::shared::one_arm::STROKES;
    pressures = crate::log::shared::one_arm::PRESSURES;
    valve_commands = crate::log::shared::one_arm::VALVE_COMMANDS;
    valve_commands_unsaturated = crate::log::shared::one_arm::VALVE_COMMANDS_UNSATURATED;
    reference_residual = crate::log::shared::one_arm::REFERENCE_RESIDUAL;
    body_estimates: "body_estimates", [13, 13], "kg, kg·m, kg·m²", "θ̂ of every body (7 links, then barrel and rod of each cylinder), 13 parameters each.";
    friction_estimates: "friction_estimates", [7, 7], "mixed", "Each actuator's friction estimates.";
    cylinder_estimates: "cylinder_estimates", [7, 4], "mixed", "Each actuator's [1/β, A_a, A_b, c_l] estimates.";
    valve_estimates: "valve_estimates", [7, 4], "mixed", "Each actuator's valve flow coefficient estimates.";
    payload_mass_estimate: "payload_mass_estimate", [], "kg", "The last body's mass estimate less the link's nominal mass.";
}

/// The metrics the single-arm run reports beyond the tracking metrics and [`TRUE_MASS`], in
/// their order.
pub const METRICS: &[&MetricSpec] = &[&PAYLOAD_MASS_FINAL, &RAMP_IN, &ESTIMATES_ON_BOUNDS_FINAL];

/// The single-arm closed loop, advanced a chunk of ticks at a time.
#[derive(Clone, Debug)]
pub struct SingleArmRun {
    plant: SingleArmPlant,
    controller: ArmController,
    state: ArmControllerState,
    path: Path,
    grasp: Pose,
    channels: Channels,
    /// The tracking metrics, accumulated over every tick.
    tracking: Tracking,
    watch: Watch,
    record: RunRecord,
    link_mass_nominal: f64,
    payload_mass: f64,
    valves: ValveOverride,
    /// The sensor monitor and its channel, when the scenario's `monitor.enabled`.
    monitor: Option<(RunMonitor<1>, monitor_channels::Channels)>,
}

impl SingleArmRun {
    /// The single-arm run a set-up describes (its `single_arm` table), whatever its
    /// `controller.kind`: the caller chose `vdc`.
    pub fn new(setup: &Setup) -> Result<Self, ScenarioError> {
        let scenario = setup.scenario();
        let s = &scenario.spec;
        if !s.faults.is_empty() {
            // The faults wrap the dual-arm environment contract; refused rather than ignored.
            return Err(ScenarioError::new(
                "faults",
                "are applied to dual-arm runs (pc, pc-adaptive, cmc); the single-arm run takes none",
            ));
        }
        if s.plant.engine != "exact" || !s.supports.is_empty() {
            // The single arm has the exact engine only; refused rather than ignored.
            return Err(ScenarioError::new(
                if s.supports.is_empty() {
                    "plant.engine"
                } else {
                    "supports"
                },
                "the single-arm run has the exact engine only, without supports",
            ));
        }
        let share = s
            .single_arm
            .as_ref()
            .ok_or_else(|| {
                ScenarioError::new(
                    "single_arm",
                    "is required by kind \"vdc\" (one arm): run the built-in single-arm-circle, or \
                     add a [single_arm] table; a dual-arm scenario takes pc, pc-adaptive or cmc",
                )
            })?
            .payload_share;
        let dual = setup.plant();
        let grasp = dual.object.grasp_left;
        // The share of the object about {O}, described in {T1} = the flange frame.
        let payload = dual
            .object
            .body
            .scaled(share)
            .in_frame(grasp.rotation.matrix(), &grasp.translation);
        let arm = dual.arms[0].clone();
        let model = SingleArmModel {
            arm: arm.clone(),
            payload,
            settings: dual.settings,
        };
        let path = setup.path().clone();
        let rest = model
            .rest_state(&path.start_pose().compose(&grasp))
            .map_err(|f| {
                ScenarioError::new(
                    path.start_key(),
                    format!(
                        "the path's start, held at the grasp, is out of reach of the arm as `arm` \
                     describes it (IK error {:.3e})",
                        f.error
                    ),
                )
            })?;
        let plant =
            SingleArmPlant::new(model, &rest, sensor_model(scenario)).map_err(invalid_start)?;
        let dt = dual.settings.control_period;
        let guess = payload.scaled(s.controller.uncertainty.inertia);
        let (controller, estimates) =
            arm_controller(&arm, Payload::Adapted(&guess), &s.controller, dt);
        let state = controller.start(&plant.measurements(), &estimates);
        let mut layout = crate::log::LogLayout::new();
        let channels = Channels::of(&layout.add_all(CHANNELS));
        let monitor = RunMonitor::new(&s.monitor, [arm.clone()], dt).map(|m| {
            let c = layout.add_all(monitor_channels::CHANNELS);
            (m, monitor_channels::Channels::of(&c))
        });
        let window = step_window(path.motion_start());
        Ok(Self {
            monitor,
            channels,
            link_mass_nominal: s.controller.uncertainty.inertia
                * arm.model.links[DOF - 1].body.mass,
            payload_mass: payload.mass,
            plant,
            controller,
            state,
            path,
            grasp,
            tracking: Tracking::new(
                TrackingChannels {
                    time: channels.time,
                    position_error: channels.position_error,
                    orientation_error: channels.orientation_error,
                    unsaturated_commands: channels.valve_commands_unsaturated,
                },
                window,
            ),
            // The payload is part of the arm's last body: there is no closure to watch.
            watch: Watch::new(vec![arm.clone()], None, dt),
            record: RunRecord::new(layout, s.trajectory.duration, dt, s.log.every)?,
            valves: ValveOverride::Controller,
        })
    }

    /// Desired flange pose and world twist at time `t`.
    fn desired(&self, t: f64) -> (Pose, Twist) {
        let p = self.path.at(t);
        let object = Pose::new(nalgebra::Rotation3::identity(), p.position);
        // {O} does not rotate, so the flange moves with {O}'s velocity.
        let twist = Twist::new(p.velocity.x, p.velocity.y, p.velocity.z, 0.0, 0.0, 0.0);
        (object.compose(&self.grasp), twist)
    }

    /// The controller's payload mass estimate: the last body's mass estimate less the nominal
    /// mass of the link itself (the controller attributes the adaptation to the payload).
    pub fn payload_mass_estimate(&self) -> f64 {
        self.state.bodies[DOF - 1][0] - self.link_mass_nominal
    }

    /// The ramp of the path's velocity step (s; 0 keeps the paper's step), for the report.
    pub fn ramp_in_s(&self) -> f64 {
        self.path.ramp_in_s()
    }

    /// The payload's true mass.
    pub fn payload_mass(&self) -> f64 {
        self.payload_mass
    }

    /// The controller's current state (its estimates among them).
    pub fn controller_state(&self) -> &ArmControllerState {
        &self.state
    }

    /// The controller's constant description (gains, bounds, nominal model).
    pub fn controller(&self) -> &ArmController {
        &self.controller
    }

    /// The plant.
    pub fn plant(&self) -> &SingleArmPlant {
        &self.plant
    }

    /// The sensor monitor, when the scenario's `monitor.enabled`.
    pub fn monitor(&self) -> Option<&RunMonitor<1>> {
        self.monitor.as_ref().map(|(m, _)| m)
    }

    /// The metrics of the ticks run so far, the step window being the half second after the
    /// hold; `None` before the first tick.
    pub fn metrics(&self) -> Option<Metrics> {
        let mut out = Metrics::default();
        if !self.tracking.write(self.record.wall_s, &mut out) {
            return None;
        }
        out.number(&PAYLOAD_MASS_FINAL, self.payload_mass_estimate());
        out.number(&RAMP_IN, self.ramp_in_s());
        out.set(
            &ESTIMATES_ON_BOUNDS_FINAL,
            MetricValue::Count(self.estimates_on_bounds()),
        );
        out.number(&TRUE_MASS, self.payload_mass);
        Some(out)
    }

    /// How many adapted estimates (bounds apart) rest on a bound now: the entries of
    /// [`ClosedLoop::estimate_bounds`] against the controller's current estimates, which are the
    /// last row logged.
    fn estimates_on_bounds(&self) -> usize {
        let s = &self.state;
        let body: Vec<f64> = s.bodies.iter().flat_map(|b| b.iter().copied()).collect();
        let actuator = |pick: fn(&ActuatorEstimates) -> &[f64]| -> Vec<f64> {
            s.actuators
                .iter()
                .flat_map(|a| pick(&a.estimates).iter().copied())
                .collect()
        };
        // In the order of estimate_bounds: bodies, then friction, cylinder, valve.
        let estimates = [
            body,
            actuator(|e| e.friction.as_slice()),
            actuator(|e| e.cylinder.as_slice()),
            actuator(|e| e.valve.as_slice()),
        ];
        self.estimate_bounds()
            .iter()
            .zip(&estimates)
            .map(|(b, now)| {
                b.lower
                    .iter()
                    .zip(&b.upper)
                    .zip(now)
                    .filter(|&((lo, hi), x)| hi > lo && (x <= lo || x >= hi))
                    .count()
            })
            .sum()
    }
}

impl ClosedLoop for SingleArmRun {
    fn tick(&mut self) -> Result<(), RunError> {
        let t = self.plant.time();
        let m = self.plant.measurements();
        let (pose, twist) = self.desired(t);
        // The controller sees the readings the monitor passed or replaced; the log keeps the
        // sensors' own.
        let out = sensor_monitor::tick_one_arm(
            self.monitor.as_mut().map(|(m, _)| m),
            t,
            &m,
            &self.controller,
            &mut self.state,
            &FlangeCommand::Pose { pose, twist },
            &Wrench::zeros(),
        );
        let truth = self.plant.state();
        let flange = self.plant.flange_pose();
        let dp = pose.translation - flange.translation;
        let dr = rotation_vector(&(pose.rotation * flange.rotation.inverse())).map(f64::to_degrees);
        let payload_mass = self.payload_mass_estimate();
        let channels = self.channels;
        let log = &mut self.record.log;
        log.push(channels.time, &[t]);
        log.push(
            channels.desired_flange_position,
            pose.translation.as_slice(),
        );
        log.push(
            channels.desired_flange_quaternion,
            &quaternion_wxyz(&pose.rotation),
        );
        log.push(channels.flange_position, flange.translation.as_slice());
        log.push(
            channels.flange_quaternion,
            &quaternion_wxyz(&flange.rotation),
        );
        log.push(channels.position_error, dp.as_slice());
        log.push(channels.orientation_error, dr.as_slice());
        log.push(channels.joint_angles, truth.q.as_slice());
        log.push(channels.desired_joint_angles, out.desired_angles.as_slice());
        log.push(channels.strokes, &m.strokes);
        log.push(channels.pressures, m.pressures.as_flattened());
        log.push(channels.valve_commands, &out.commands);
        log.push(
            channels.valve_commands_unsaturated,
            &out.commands_unsaturated,
        );
        log.push(channels.reference_residual, &[out.reference_residual]);
        for b in &self.state.bodies {
            log.push(channels.body_estimates, b.as_slice());
        }
        for a in &self.state.actuators {
            log.push(channels.friction_estimates, a.estimates.friction.as_slice());
            log.push(channels.cylinder_estimates, a.estimates.cylinder.as_slice());
            log.push(channels.valve_estimates, a.estimates.valve.as_slice());
        }
        log.push(channels.payload_mass_estimate, &[payload_mass]);
        if let Some((monitor, c)) = &self.monitor {
            log.push(c.sensor_flags, monitor.flags().as_flattened());
        }
        self.tracking.observe(log);
        let checked = finite_commands(t, 0, &out.commands_unsaturated)
            .and_then(|()| self.watch.check(t, std::slice::from_ref(&truth), None))
            .and_then(|()| {
                let mut commands = out.commands;
                self.valves.apply(&mut commands, &out.commands_unsaturated);
                self.plant
                    .step(&commands)
                    .map_err(|e| RunError::plant(t, e))
            });
        // The row of the tick a run stops at is kept whatever log.every keeps.
        self.record.log.end_row_keeping(checked.is_err());
        checked
    }

    fn set_valve_override(&mut self, valves: ValveOverride) -> Result<(), ScenarioError> {
        valves.check(DOF, "valves")?;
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
        "vdc"
    }

    fn warnings(&self) -> Vec<String> {
        let mut out: Vec<String> = crate::closed_loop::saturation_warning(self.metrics().as_ref())
            .into_iter()
            .collect();
        if let Some((monitor, _)) = &self.monitor {
            out.extend(monitor.warnings());
        }
        out
    }

    fn true_mass(&self) -> f64 {
        self.payload_mass
    }

    fn time(&self) -> f64 {
        self.plant.time()
    }

    /// The body estimates' bounds, then the actuators' friction, cylinder and valve estimates'.
    fn estimate_bounds(&self) -> Vec<EstimateBounds> {
        let c = &self.controller;
        let body = |upper: bool| -> Vec<f64> {
            c.body_adaptation
                .iter()
                .flat_map(|a| (if upper { a.upper } else { a.lower }).as_slice().to_vec())
                .collect()
        };
        let mut out = vec![EstimateBounds {
            name: channel::body_estimates.name,
            lower: body(false),
            upper: body(true),
        }];
        let actuators = [
            channel::friction_estimates.name,
            channel::cylinder_estimates.name,
            channel::valve_estimates.name,
        ];
        for (which, name) in actuators.into_iter().enumerate() {
            let side = |upper: bool| -> Vec<f64> {
                c.actuators
                    .iter()
                    .flat_map(|a| {
                        let a = &a.adaptation;
                        let (lo, hi) = match which {
                            0 => (a.friction.lower.as_slice(), a.friction.upper.as_slice()),
                            1 => (a.cylinder.lower.as_slice(), a.cylinder.upper.as_slice()),
                            _ => (a.valve.lower.as_slice(), a.valve.upper.as_slice()),
                        };
                        (if upper { hi } else { lo }).to_vec()
                    })
                    .collect()
            };
            out.push(EstimateBounds {
                name,
                lower: side(false),
                upper: side(true),
            });
        }
        out
    }

    fn metrics(&self) -> Option<Metrics> {
        SingleArmRun::metrics(self)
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

const _: () = assert!(channel::body_estimates.width() == BODIES * PARAMETERS);
