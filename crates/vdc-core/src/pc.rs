//! Separate position control (PC), the baseline of the dual-arm experiment: each arm tracks the
//! desired object pose composed with its constant grasp transform by IK mode (i); no object loop,
//! no internal-force feedback. What each arm believes it carries is [`PcPayload`]: the paper's PC
//! (§3.1–3.2 of the paper) holds half the controller's initial object estimate fixed in each last
//! body, since the object is unknown to it, while the links' own parameters adapt as the single
//! arm's do.

use crate::arm_controller::{ArmController, ArmControllerState, ArmEstimates, FlangeCommand};
use crate::dual_arm::{
    DualArmController, DualTick, body_frames, estimate_object, flanges, quaternion,
};
use crate::gains::ControllerSpec;
use crate::nominal::{Payload, arm_controller, initial_object};
use crate::object_controller::{ObjectDesired, ObjectTick};
use dualarm_model::ArmMeasurements;
use dualarm_model::arm_model::BodyFrames;
use dualarm_model::machine::ArmSetup;
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::{Pose, Wrench, join};

/// Separate position control: two arm controllers, unchanged.
#[derive(Clone, Debug, PartialEq)]
pub struct PcController {
    /// Arm 1 (left) and arm 2 (right).
    pub arms: [ArmController; 2],
    /// {T1} and {T2} in {O}.
    pub grasp: [Pose; 2],
}

/// The PC baseline's memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcState {
    /// Each arm's state.
    pub arms: [ArmControllerState; 2],
}

impl PcController {
    /// The state at the first measurements.
    pub fn start(&self, m: &[ArmMeasurements; 2], estimates: &[ArmEstimates; 2]) -> PcState {
        PcState {
            arms: [0, 1].map(|i| self.arms[i].start(&m[i], &estimates[i])),
        }
    }

    /// One control period towards the desired object motion, written into `out` (every field);
    /// `frames` is storage for the arms' body frames, written before it is read.
    pub fn tick(
        &self,
        state: &mut PcState,
        m: &[ArmMeasurements; 2],
        desired: &ObjectDesired,
        frames: &mut [BodyFrames; 2],
        out: &mut DualTick,
    ) {
        let qd = [0, 1].map(|i| self.arms[i].joint_rates(&mut state.arms[i], &m[i]));
        body_frames(&self.arms, m, frames);
        let k = flanges(&self.arms, frames);
        let o = estimate_object(&k, &qd, &self.grasp.map(|g| g.inverse()));
        let target = Pose::new(desired.rotation, desired.position);
        out.object = ObjectTick::default();
        out.object_position = o.position;
        out.object_quaternion = quaternion(&o.rotation);
        out.disagreement = (o.disagreement_m, o.disagreement_rad);
        for i in 0..2 {
            // The grasp moves with the object: v_i = ẋ_d + ω_d × (R_d p_i), ω_i = ω_d.
            let pose = target.compose(&self.grasp[i]);
            let lever = pose.translation - desired.position;
            let w = desired.angular_velocity;
            let command = FlangeCommand::Pose {
                pose,
                twist: join(&(desired.velocity + w.cross(&lever)), &w),
            };
            self.arms[i].control(
                &mut state.arms[i],
                &m[i],
                &frames[i],
                &qd[i],
                &command,
                &Wrench::zeros(),
                &mut out.arms[i],
            );
        }
    }
}

/// PC started: what a machine runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Pc {
    /// The constant description.
    pub controller: PcController,
    /// Its memory.
    pub state: PcState,
    /// Storage for the arms' body frames within a tick (every entry written before it is read).
    frames: [BodyFrames; 2],
}

/// What each arm of a PC carries in its last body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcPayload {
    /// Half the initial object estimate, held fixed: the paper's PC.
    Fixed,
    /// Half the initial object estimate, adapted with the last link: a baseline stronger than the
    /// paper's, which learns the object through each arm's own adaptation.
    Adapted,
    /// No object model at all: the object reaches each arm only through its feedback.
    None,
}

impl Pc {
    /// PC for the arms `arms` holding the object at the grasps `grasp` ({T1}, {T2} in {O}), with
    /// `gains` and control period `dt`, started from the first readings `first`. Each arm carries
    /// half the gains' initial object estimate (centre of mass at its place in {O}) in its flange
    /// frame {Ti}, as `payload` says.
    pub fn new(
        arms: &[ArmSetup; 2],
        grasp: [Pose; 2],
        gains: &ControllerSpec,
        payload: PcPayload,
        dt: f64,
        first: &[ArmMeasurements; 2],
    ) -> Self {
        let half = initial_object(gains).scaled(0.5);
        let [a, b] = [0, 1].map(|i| {
            let body = half.in_frame(grasp[i].rotation.matrix(), &grasp[i].translation);
            let carried = match payload {
                PcPayload::Fixed => Payload::Fixed(&body),
                PcPayload::Adapted => Payload::Adapted(&body),
                PcPayload::None => Payload::None,
            };
            arm_controller(&arms[i], carried, gains, dt)
        });
        let controller = PcController {
            arms: [a.0, b.0],
            grasp,
        };
        let state = controller.start(first, &[a.1, b.1]);
        Self {
            controller,
            state,
            frames: Default::default(),
        }
    }
}

impl DualArmController for Pc {
    fn tick_into(&mut self, m: &[ArmMeasurements; 2], desired: &ObjectDesired, out: &mut DualTick) {
        self.controller
            .tick(&mut self.state, m, desired, &mut self.frames, out);
    }

    fn estimates(&mut self) -> (&mut [ArmControllerState; 2], Option<&mut Parameters>) {
        (&mut self.state.arms, None)
    }
}
