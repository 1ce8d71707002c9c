//! Compliance motion control (CMC) of the held object, the paper's method: the object controller
//! gives each arm its required flange twist (eq. 17), integrated by IK mode (ii), and its required
//! tip wrench (eq. 22); the object's pose and twist come from the arms' forward kinematics.

use crate::arm_controller::{ArmController, ArmControllerState, ArmEstimates, FlangeCommand};
use crate::dual_arm::{
    DualArmController, DualTick, body_frames, estimate_object, flanges, quaternion,
};
use crate::gains::ControllerSpec;
use crate::nominal::{GainsError, Payload, arm_controller, object_controller};
use crate::object_controller::{
    ObjectController, ObjectControllerState, ObjectDesired, ObjectMeasured,
};
use dualarm_model::ArmMeasurements;
use dualarm_model::arm_model::BodyFrames;
use dualarm_model::machine::ArmSetup;
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::{Pose, Twist};

/// Compliance motion control: the object controller over two arm controllers.
#[derive(Clone, Debug, PartialEq)]
pub struct CmcController {
    /// Arm 1 (left) and arm 2 (right), without the object in their last bodies.
    pub arms: [ArmController; 2],
    /// The object level.
    pub object: ObjectController,
    /// Whether the object's required velocity includes the arms' joint-level feedback c̄
    /// ([`crate::object_controller`]); false is eq. (14) literally.
    pub arm_feedback: bool,
}

/// CMC's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CmcState {
    /// Each arm's state.
    pub arms: [ArmControllerState; 2],
    /// The object controller's state.
    pub object: ObjectControllerState,
}

impl CmcController {
    /// The state at the first measurements, with θ̂_O(0) = `object_estimate`.
    pub fn start(
        &self,
        m: &[ArmMeasurements; 2],
        estimates: &[ArmEstimates; 2],
        object_estimate: Parameters,
    ) -> CmcState {
        CmcState {
            arms: [0, 1].map(|i| self.arms[i].start(&m[i], &estimates[i])),
            object: self.object.start(object_estimate),
        }
    }

    /// One control period towards the desired object motion, written into `out` (every field);
    /// `frames` is storage for the arms' body frames, written before it is read.
    pub fn tick(
        &self,
        state: &mut CmcState,
        m: &[ArmMeasurements; 2],
        desired: &ObjectDesired,
        frames: &mut [BodyFrames; 2],
        out: &mut DualTick,
    ) {
        let qd = [0, 1].map(|i| self.arms[i].joint_rates(&mut state.arms[i], &m[i]));
        body_frames(&self.arms, m, frames);
        let k = flanges(&self.arms, frames);
        let o = estimate_object(&k, &qd, self.object.grasp_inverse());
        let arm_feedback = if self.arm_feedback {
            // c_i = λ J_i(q_i)(q_d,i − q_i) with the q_d this tick's q̇_r will use, moved to {O}.
            let c = [0, 1].map(|i| {
                let a = &self.arms[i];
                let flange = k[i].1 * ((state.arms[i].reference.q - m[i].q) * a.joint_gain);
                self.object.twist_to_object(i, &flange)
            });
            (c[0] + c[1]) * 0.5
        } else {
            Twist::zeros()
        };
        let measured = ObjectMeasured {
            position: o.position,
            rotation: o.rotation,
            twist: o.twist,
            wrist: [m[0].wrist, m[1].wrist],
            arm_feedback,
        };
        out.object = self.object.tick(&mut state.object, &measured, desired);
        out.object_position = o.position;
        out.object_quaternion = quaternion(&o.rotation);
        out.disagreement = (o.disagreement_m, o.disagreement_rad);
        let object = &out.object;
        for i in 0..2 {
            self.arms[i].control(
                &mut state.arms[i],
                &m[i],
                &frames[i],
                &qd[i],
                &FlangeCommand::Twist(object.required_flange_twists[i]),
                &object.required_grasp_wrenches[i],
                &mut out.arms[i],
            );
        }
    }
}

/// CMC started: what a machine runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Cmc {
    /// The constant description.
    pub controller: CmcController,
    /// Its memory.
    pub state: CmcState,
    /// Storage for the arms' body frames within a tick (every entry written before it is read).
    frames: [BodyFrames; 2],
}

impl Cmc {
    /// CMC for the arms `arms` holding the object at the grasps `grasp` ({T1}, {T2} in {O}), with
    /// `gains` and control period `dt`, started from the first readings `first` with θ̂_O(0) the
    /// gains' initial object estimate.
    pub fn new(
        arms: &[ArmSetup; 2],
        grasp: [Pose; 2],
        gains: &ControllerSpec,
        dt: f64,
        first: &[ArmMeasurements; 2],
    ) -> Result<Self, GainsError> {
        let [a, b] = [0, 1].map(|i| arm_controller(&arms[i], Payload::None, gains, dt));
        let (object, theta) = object_controller(gains, grasp, arms[0].model.gravity, dt)?;
        let controller = CmcController {
            arms: [a.0, b.0],
            object,
            arm_feedback: gains.object.arm_feedback,
        };
        let state = controller.start(first, &[a.1, b.1], theta);
        Ok(Self {
            controller,
            state,
            frames: Default::default(),
        })
    }
}

impl DualArmController for Cmc {
    fn tick_into(&mut self, m: &[ArmMeasurements; 2], desired: &ObjectDesired, out: &mut DualTick) {
        self.controller
            .tick(&mut self.state, m, desired, &mut self.frames, out);
    }

    fn estimates(&mut self) -> (&mut [ArmControllerState; 2], Option<&mut Parameters>) {
        (&mut self.state.arms, Some(&mut self.state.object.estimate))
    }
}
