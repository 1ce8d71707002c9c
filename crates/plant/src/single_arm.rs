//! One hydraulic arm with a payload welded to its flange: the plant of the single-arm VDC
//! experiment. The payload is a rigid body fixed in the flange frame, so the arm carries it as part
//! of its last link; the wrist sensor reads the wrench the flange applies to it.
//!
//! ```text
//! M(q) q̈ + h(q, q̇) = τ(actuators)      (link 7 and the payload as one body)
//! ^F F_wrist = M_P V̇_F + C_P(ω_F) V_F + G_P
//! ```

use crate::dynamics::{actuator_torques, all_finite};
use crate::environment::{
    Parameter, check_parameter, set_actuator_parameter, visit_actuator_parameters,
};
use crate::error::PlantError;
use crate::integrator::{put_spools, rk4, spool_paths};
use crate::model::PlantSettings;
use crate::sensors::{NoiseSource, SensorModel};
use crate::state::{ARM_LEN, ArmState};
use dualarm_hydraulics::valve::Edges;
use dualarm_hydraulics::{ActuatorForces, SpoolMotion};
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_f64s};
use dualarm_model::cholesky::Cholesky;
use dualarm_model::ik::{IkFailure, IkSettings, solve};
use dualarm_model::machine::ArmSetup;
use dualarm_model::{ArmMeasurements, ArmModel, DOF, JointVector, Pose, RigidBody, Wrench};
use nalgebra::SVector;

/// The flat state of one arm: q, q̇ and the actuator states.
pub type ArmStateVector = SVector<f64, ARM_LEN>;

/// The constant description of the single-arm plant.
#[derive(Clone, Debug, PartialEq)]
pub struct SingleArmModel {
    /// The arm and its actuators (without the payload).
    pub arm: ArmSetup,
    /// The payload's inertial parameters in the flange frame.
    pub payload: RigidBody,
    /// Integrator settings (the closure settings are unused).
    pub settings: PlantSettings,
}

impl SingleArmModel {
    /// The arm model whose last link carries the payload.
    pub fn loaded_arm(&self) -> ArmModel {
        self.arm.model.with_payload(&self.payload)
    }

    /// At rest with the flange at `flange_pose`: IK from the arm's posture, and every actuator
    /// holding the static torque of the arm and its payload with the chamber against the load at
    /// the settings' fraction of the supply pressure.
    pub fn rest_state(&self, flange_pose: &Pose) -> Result<ArmState, IkFailure> {
        let arm = &self.arm;
        let q = solve(
            &arm.model,
            flange_pose,
            &arm.posture,
            &arm.posture,
            &IkSettings::default(),
        )?;
        let tau = self.loaded_arm().gravity_torques(&q, true);
        Ok(ArmState {
            q,
            qd: JointVector::zeros(),
            actuators: std::array::from_fn(|j| {
                let a = &arm.actuators[j].model;
                let (_, _, lever) = arm.stroke(j, q[j], 0.0);
                a.rest_state(
                    tau[j] / lever,
                    self.settings.low_side_fraction * a.supply.supply_pressure,
                )
            }),
        })
    }
}

/// What one derivative evaluation computes besides the state rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SingleArmOutputs {
    /// The wrench the flange applies to the payload, flange axes (the wrist sensor).
    pub wrist: Wrench,
    /// Joint torques the actuators produce (N·m).
    pub joint_torques: JointVector,
    /// Joint accelerations (rad/s²).
    pub joint_accelerations: JointVector,
    /// Forces (or torques) along each actuator's stroke.
    pub actuator_forces: [ActuatorForces; DOF],
}

/// The single-arm plant: the state, its integrator and its sensors.
#[derive(Clone, Debug)]
pub struct SingleArmPlant {
    model: SingleArmModel,
    loaded: ArmModel,
    x: ArmStateVector,
    start_time: f64,
    steps: u64,
    outputs: SingleArmOutputs,
    sensors: SensorModel,
    noise: NoiseSource,
    /// The noise generator before `measured` drew from it, for [`SingleArmPlant::replace_state`].
    noise_before: NoiseSource,
    measured: ArmMeasurements,
    /// Each valve's flow coefficients as built, which [`Parameter::ValveFlowGain`] scales.
    built_flows: [Edges; DOF],
    /// The commands of the last step, under which `outputs` were computed.
    last_commands: [f64; DOF],
    /// The valves' spool motions for the step size.
    spools: [SpoolMotion; DOF],
}

impl SingleArmPlant {
    /// The plant at `state`, time 0, valves closed, with sensors `sensors`.
    pub fn new(
        model: SingleArmModel,
        state: &ArmState,
        sensors: SensorModel,
    ) -> Result<Self, PlantError> {
        let mut x = ArmStateVector::zeros();
        state.write(x.as_mut_slice());
        let loaded = model.loaded_arm();
        let built_flows = model.arm.actuators.map(|a| a.model.valve.flow);
        let mut plant = Self {
            built_flows,
            noise: NoiseSource::new(sensors.seed),
            noise_before: NoiseSource::new(sensors.seed),
            last_commands: [0.0; DOF],
            spools: Default::default(),
            model,
            loaded,
            x,
            start_time: 0.0,
            steps: 0,
            outputs: SingleArmOutputs::default(),
            sensors,
            measured: ArmMeasurements::default(),
        };
        plant.outputs = plant.derivative(&x, &[0.0; DOF])?.1;
        plant.sample();
        Ok(plant)
    }

    /// State rates and outputs at `x` under `commands`.
    pub fn derivative(
        &self,
        x: &ArmStateVector,
        commands: &[f64; DOF],
    ) -> Result<(ArmStateVector, SingleArmOutputs), PlantError> {
        if !all_finite(x) {
            return Err(PlantError::NonFinite);
        }
        let st = ArmState::read(x.as_slice());
        let t = self.loaded.terms(&st.q, &st.qd);
        let mut dx = ArmStateVector::zeros();
        let mut out = SingleArmOutputs::default();
        let tau = actuator_torques(
            &self.model.arm,
            &st,
            &t.triangles,
            commands,
            dx.as_mut_slice(),
            &mut out.actuator_forces,
        );
        let factor = Cholesky::new(t.mass).ok_or(PlantError::SingularClosure)?;
        let qdd = factor.back(&factor.forward(&(tau - t.bias)));
        dx.fixed_rows_mut::<DOF>(0).copy_from(&st.qd);
        dx.fixed_rows_mut::<DOF>(DOF).copy_from(&qdd);
        let vdot = t.jacobian * qdd + t.flange_bias_acceleration;
        let g_up = t.flange_pose.rotation.inverse() * (-self.loaded.gravity);
        out.wrist = self.model.payload.net_wrench(&t.flange_twist, &vdot, &g_up);
        out.joint_torques = tau;
        out.joint_accelerations = qdd;
        Ok((dx, out))
    }

    fn sample(&mut self) {
        self.noise_before = self.noise.clone();
        let st = self.state();
        let ideal = ArmMeasurements {
            q: st.q,
            strokes: std::array::from_fn(|j| self.model.arm.stroke(j, st.q[j], 0.0).0),
            pressures: std::array::from_fn(|j| [st.actuators[j].pa, st.actuators[j].pb]),
            wrist: self.outputs.wrist,
            supply: self.model.arm.actuators[0].model.supply.supply_pressure,
        };
        self.measured = self.sensors.corrupt_arm(&ideal, &mut self.noise);
        self.measured.supply = self.sensors.corrupt_supply(ideal.supply, &mut self.noise);
    }

    /// The true state (for analysis, never for the controller).
    pub fn state(&self) -> ArmState {
        ArmState::read(self.x.as_slice())
    }

    /// Outputs at the current state.
    pub fn outputs(&self) -> &SingleArmOutputs {
        &self.outputs
    }

    /// The constant description.
    pub fn model(&self) -> &SingleArmModel {
        &self.model
    }

    /// The arm model with the payload in its last link (the true dynamics).
    pub fn loaded_arm(&self) -> &ArmModel {
        &self.loaded
    }

    /// The true flange pose.
    pub fn flange_pose(&self) -> Pose {
        self.loaded.flange_pose(&self.state().q)
    }

    /// Visits every value that decides the plant's future beyond its construction, as exact
    /// bits ([`dualarm_model::bits`]), then computes the outputs and the readings again as a step
    /// computes them (as [`crate::environment::Environment::visit_bits`] for the dual-arm
    /// engines).
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), PlantError> {
        visit_f64s(v, &|| "plant.x".into(), self.x.as_mut_slice());
        visit_f64(v, &|| "plant.start_time".into(), &mut self.start_time);
        v.word(&|| "plant.steps".into(), &mut self.steps);
        visit_f64s(v, &|| "plant.last_commands".into(), &mut self.last_commands);
        self.noise_before.visit_bits(v, "plant.noise");
        visit_actuator_parameters(v, "plant.arm1", &mut self.model.arm.actuators);
        self.outputs = self.derivative(&self.x, &self.last_commands)?.1;
        self.noise = self.noise_before.clone();
        self.sample();
        Ok(())
    }

    /// Replaces the state mid-run (checked), keeping the time, the parameters and the noise
    /// generator: the outputs follow the new state under the last step's commands, and the
    /// readings are taken again with this period's noise, as
    /// [`Environment::replace_state`](crate::environment::Environment::replace_state) does for
    /// the dual-arm engines.
    pub fn replace_state(&mut self, state: &ArmState) -> Result<(), PlantError> {
        state.check()?;
        let mut x = ArmStateVector::zeros();
        state.write(x.as_mut_slice());
        self.outputs = self.derivative(&x, &self.last_commands)?.1;
        self.x = x;
        self.noise = self.noise_before.clone();
        self.sample();
        Ok(())
    }
}

/// The truth of the single-arm environment (for analysis, never for the controller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmTruth {
    /// Joint angles, rates and actuator states.
    pub arm: ArmState,
    /// The flange's pose in the world.
    pub flange: Pose,
    /// The wrench the flange applies to the payload, flange axes.
    pub wrist: Wrench,
}

/// The single-arm sibling of [`Environment`](crate::environment::Environment): the same contract for one arm and its payload.
/// [`Parameter::ValveFlowGain`] takes arm 0, and [`Parameter::Object`] is the payload, described
/// in the flange frame.
pub trait ArmEnvironment: Send + Sync {
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// The period over which [`ArmEnvironment::step`] holds its commands (s).
    fn control_period(&self) -> f64;
    /// The sensors at the current time.
    fn measurements(&self) -> ArmMeasurements;
    /// Holds `commands` over one control period.
    fn step(&mut self, commands: &[f64; DOF]) -> Result<(), PlantError>;
    /// The truth at the current time.
    fn truth(&self) -> ArmTruth;
    /// Replaces the state (checked, naming the field) and the time.
    fn set_state(&mut self, state: &ArmState, time: f64) -> Result<(), PlantError>;
    /// Changes a named parameter from now on (checked, naming it).
    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError>;
}

impl ArmEnvironment for SingleArmPlant {
    fn time(&self) -> f64 {
        // Counted in periods, so that 12 000 steps do not accumulate rounding.
        self.start_time + self.steps as f64 * self.model.settings.control_period
    }

    fn control_period(&self) -> f64 {
        self.model.settings.control_period
    }

    fn measurements(&self) -> ArmMeasurements {
        self.measured
    }

    fn step(&mut self, commands: &[f64; DOF]) -> Result<(), PlantError> {
        let s = &self.model.settings;
        let h = s.control_period / s.substeps as f64;
        for (m, a) in self.spools.iter_mut().zip(&self.model.arm.actuators) {
            m.refit(&a.model.valve, h);
        }
        let mut x = self.x;
        for _ in 0..s.substeps {
            let paths = spool_paths(&self.spools, x.as_slice(), 0, commands);
            let rates = |y: &ArmStateVector| self.derivative(y, commands).map(|(d, _)| d);
            x = rk4(rates, &x, h, |y, s| {
                put_spools(y.as_mut_slice(), 0, &paths, s)
            })?;
        }
        self.outputs = self.derivative(&x, commands)?.1;
        self.x = x;
        self.last_commands = *commands;
        self.steps += 1;
        self.sample();
        Ok(())
    }

    fn truth(&self) -> ArmTruth {
        ArmTruth {
            arm: self.state(),
            flange: self.flange_pose(),
            wrist: self.outputs.wrist,
        }
    }

    fn set_state(&mut self, state: &ArmState, time: f64) -> Result<(), PlantError> {
        state.check()?;
        let mut x = ArmStateVector::zeros();
        state.write(x.as_mut_slice());
        if !time.is_finite() {
            return Err(PlantError::InvalidInput {
                field: "time",
                requirement: "finite",
            });
        }
        self.outputs = self.derivative(&x, &[0.0; DOF])?.1;
        self.last_commands = [0.0; DOF];
        self.x = x;
        self.start_time = time;
        self.steps = 0;
        self.sample();
        Ok(())
    }

    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        check_parameter(&parameter)?;
        match parameter {
            Parameter::ValveFlowGain { arm, .. } if arm != 0 => Err(PlantError::InvalidInput {
                field: "valve_flow_gain",
                requirement: "for arm 0 (the single arm)",
            }),
            Parameter::Object(body) => {
                self.model.payload = body;
                self.loaded = self.model.loaded_arm();
                Ok(())
            }
            _ => {
                set_actuator_parameter(&mut self.model.arm.actuators, &self.built_flows, &parameter)
            }
        }?;
        // The outputs of the current state (the wrist wrench among them) follow the parameters.
        self.outputs = self.derivative(&self.x, &[0.0; DOF])?.1;
        Ok(())
    }
}
