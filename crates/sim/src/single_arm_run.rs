//! The closed loop of the single-arm experiment (`controller.kind = "vdc"`): the left arm with
//! part of the object welded to its flange, under adaptive VDC, following the left flange's path
//! of the dual-arm experiment (eq. 29 composed with the grasp transform, orientation constant).
//!
//! Per 1 ms tick: read the sensors, run the controller, log, hold the commands over one period.
//! The controller sees only the measurements; the log's errors come from the plant's true pose.

use crate::ScenarioError;
use crate::closed_loop::{ClosedLoop, RunRecord};
use crate::controller_setup::arm_controller;
use crate::metrics::{TrackingMetrics, tracking_metrics};
use crate::plant_setup::{invalid_start, plant_model, sensor_model};
use crate::scenario::Scenario;
use crate::trajectory::Path;
use dualarm_model::arm_model::BODIES;
use dualarm_model::regressor::PARAMETERS;
use dualarm_model::spatial::{quaternion_wxyz, rotation_vector};
use dualarm_model::{DOF, Pose, Twist, Wrench};
use dualarm_plant::dynamics::PlantError;
use dualarm_plant::single_arm::{SingleArmModel, SingleArmPlant};
use dualarm_vdc_core::arm_controller::{ArmController, ArmControllerState, FlangeCommand};

/// The log's channels: (name, width).
pub const CHANNELS: &[(&str, usize)] = &[
    ("time", 1),
    ("desired_flange_position", 3),
    ("desired_flange_quaternion", 4),
    ("flange_position", 3),
    ("flange_quaternion", 4),
    ("position_error", 3),
    ("orientation_error_deg", 3),
    ("joint_angles", DOF),
    ("desired_joint_angles", DOF),
    ("strokes", DOF),
    ("pressures", 2 * DOF),
    ("valve_commands", DOF),
    ("valve_commands_unsaturated", DOF),
    ("reference_residual", 1),
    ("body_estimates", BODIES * PARAMETERS),
    ("friction_estimates", DOF * 7),
    ("cylinder_estimates", DOF * 4),
    ("valve_estimates", DOF * 4),
    ("payload_mass_estimate", 1),
];

/// The single-arm closed loop, advanced a chunk of ticks at a time.
#[derive(Clone, Debug)]
pub struct SingleArmRun {
    plant: SingleArmPlant,
    controller: ArmController,
    state: ArmControllerState,
    path: Path,
    grasp: Pose,
    record: RunRecord,
    link_mass_nominal: f64,
    payload_mass: f64,
}

impl SingleArmRun {
    /// The single-arm run a scenario describes (its `single_arm` table), whatever its
    /// `controller.kind`: the caller chose `vdc`.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        let s = &scenario.spec;
        let share = s
            .single_arm
            .as_ref()
            .ok_or_else(|| ScenarioError::new("single_arm", "is required by kind \"vdc\""))?
            .payload_share;
        let dual = plant_model(scenario)?;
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
        let path = Path::from_spec(&s.trajectory)?;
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
        let (controller, estimates) = arm_controller(&arm, Some(&guess), &s.controller, dt);
        let state = controller.start(&plant.measurements(), &estimates);
        Ok(Self {
            link_mass_nominal: s.controller.uncertainty.inertia
                * arm.model.links[DOF - 1].body.mass,
            payload_mass: payload.mass,
            plant,
            controller,
            state,
            path,
            grasp,
            record: RunRecord::new(CHANNELS, s.trajectory.duration, dt)?,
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

    /// The shared metrics of the ticks run so far, the step window being the half second after
    /// the hold.
    pub fn metrics(&self) -> Option<TrackingMetrics> {
        let h = self.path.motion_start();
        tracking_metrics(&self.record.log, (h, h + 0.5))
    }
}

impl ClosedLoop for SingleArmRun {
    fn tick(&mut self) -> Result<(), PlantError> {
        let t = self.plant.time();
        let m = self.plant.measurements();
        let (pose, twist) = self.desired(t);
        let out = self.controller.tick(
            &mut self.state,
            &m,
            &FlangeCommand::Pose { pose, twist },
            &Wrench::zeros(),
        );
        let truth = self.plant.state();
        let flange = self.plant.flange_pose();
        let dp = pose.translation - flange.translation;
        let dr = rotation_vector(&(pose.rotation * flange.rotation.inverse())).map(f64::to_degrees);
        let payload_mass = self.payload_mass_estimate();
        let log = &mut self.record.log;
        log.push(0, &[t]);
        log.push(1, pose.translation.as_slice());
        log.push(2, &quaternion_wxyz(&pose.rotation));
        log.push(3, flange.translation.as_slice());
        log.push(4, &quaternion_wxyz(&flange.rotation));
        log.push(5, dp.as_slice());
        log.push(6, dr.as_slice());
        log.push(7, truth.q.as_slice());
        log.push(8, out.desired_angles.as_slice());
        log.push(9, &m.strokes);
        log.push(10, m.pressures.as_flattened());
        log.push(11, &out.commands);
        log.push(12, &out.commands_unsaturated);
        log.push(13, &[out.reference_residual]);
        for b in &self.state.bodies {
            log.push(14, b.as_slice());
        }
        for a in &self.state.actuators {
            log.push(15, a.estimates.friction.as_slice());
            log.push(16, a.estimates.cylinder.as_slice());
            log.push(17, a.estimates.valve.as_slice());
        }
        log.push(18, &[payload_mass]);
        log.end_row();
        self.plant.step(&out.commands)
    }

    fn record(&self) -> &RunRecord {
        &self.record
    }

    fn record_mut(&mut self) -> &mut RunRecord {
        &mut self.record
    }
}
