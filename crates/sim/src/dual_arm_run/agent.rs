//! A dual-arm run as a learning agent sees it ([`crate::agent`]).

use super::DualArmRun;
use crate::agent::{AgentView, RateFilters};
use crate::setup::Setup;
use dualarm_model::internal_force::{internal_wrench, net_wrench};
use dualarm_model::spatial::{quaternion_wxyz, rotation_vector};
use dualarm_model::{ArmModel, DOF, Pose, Twist};
use dualarm_plant::environment::Environment;
use dualarm_vdc_core::object_controller::object_from_flanges;
use std::sync::Arc;

/// What the observation's kinematics need, shared by a run and its snapshots, and its filters.
#[derive(Clone, Debug)]
pub(crate) struct AgentParts {
    arms: Arc<[ArmModel; 2]>,
    /// {T1} and {T2} in {O}.
    grasp: [Pose; 2],
    /// Fed each tick with the encoders the controller reads. Kept by snapshots, not by a run's
    /// saved bits: a resumed run's rates restart from its first encoders.
    pub(crate) rates: RateFilters,
    /// The valve commands the last tick applied.
    pub(crate) applied: [f64; 2 * DOF],
}

impl AgentParts {
    pub(crate) fn of(setup: &Setup) -> Self {
        let model = setup.plant();
        let filters = &setup.scenario().spec.controller.filters;
        Self {
            arms: Arc::new([model.arms[0].model.clone(), model.arms[1].model.clone()]),
            grasp: [model.object.grasp_left, model.object.grasp_right],
            rates: RateFilters::new(
                filters.rate_cutoff_hz,
                filters.damping,
                model.settings.control_period,
            ),
            applied: [0.0; 2 * DOF],
        }
    }
}

impl<E: Environment + Clone + 'static> DualArmRun<E> {
    /// The agent's view now: the readings the next tick's controller gets.
    pub(super) fn view(&self) -> AgentView {
        let parts = &self.agent;
        let m = self.plant.measurements();
        let rates = parts.rates.peek(&m.q);
        let mut o = Vec::with_capacity(2 * (5 * DOF + 6) + 1 + 19);
        for (i, arm_rates) in rates.iter().enumerate() {
            for (j, rate) in arm_rates.iter().enumerate() {
                let [p_a, p_b] = m.pressures[i][j];
                o.extend([m.q[i][j], *rate, m.strokes[i][j], p_a, p_b]);
            }
            o.extend(m.wrist[i].iter());
        }
        o.push(m.supply);
        let desired = self.path.at(self.plant.time());
        o.extend(desired.position.iter());
        o.extend(quaternion_wxyz(&desired.rotation));
        o.extend(desired.velocity.iter());
        o.extend(desired.angular_velocity.iter());
        let flanges = [0, 1].map(|i| parts.arms[i].flange_pose(&m.q[i]));
        let estimate = object_from_flanges(&flanges, &[Twist::zeros(); 2], &parts.grasp);
        o.extend((desired.position - estimate.position).iter());
        o.extend(rotation_vector(&(desired.rotation * estimate.rotation.inverse())).iter());
        let (u1, u2) = (&self.grasp_u[0], &self.grasp_u[1]);
        let excess = |f1, f2| {
            internal_wrench(u1, u2, f1, f2) - self.eta_opt_map * net_wrench(u1, u2, f1, f2)
        };
        let measured = excess(&m.wrist[0], &m.wrist[1]);
        let truth = self.plant.truth();
        let object = &truth.object;
        let rotation = object.orientation.to_rotation_matrix();
        let [f1, f2] = truth.grasp_wrenches;
        let mut t = Vec::with_capacity(40);
        t.extend(object.position.iter());
        t.extend(quaternion_wxyz(&rotation));
        t.extend(object.twist.iter());
        t.extend(f1.iter());
        t.extend(f2.iter());
        t.extend(excess(&f1, &f2).iter());
        t.extend((desired.position - object.position).iter());
        t.extend(rotation_vector(&(desired.rotation * rotation.inverse())).iter());
        AgentView {
            observation: o,
            truth: t,
            applied: parts.applied,
            measured_excess: measured.into(),
        }
    }
}
