//! The environment contract every engine keeps: valve commands in, sensor readings out, and for
//! analysis the truth in engine-neutral named fields (never a solver's state vector), a state to
//! start from and named parameters that can change mid-run. The exact plant of this crate
//! ([`RigidPlant`]) keeps it; a second engine (`crates/plant-<engine>`) or a fault that wraps an
//! environment keeps it too, and the closed loop and the controllers need nothing else.

use crate::dynamics::{Dynamics, ObjectTerms, PlantOutputs, derivative};
use crate::error::PlantError;
use crate::integrator::Workspace;
use crate::model::PlantModel;
use crate::sensors::{NoiseSource, SensorModel, measure, measure_at};
use crate::state::{ArmState, ObjectState, PlantState, StateVector};
use dualarm_hydraulics::valve::Edges;
use dualarm_model::arm_model::CYLINDERS;
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_f64s};
use dualarm_model::machine::JointActuator;
use dualarm_model::triangle::TriangleState;
use dualarm_model::{DOF, Measurements, RigidBody, ValveCommands, Wrench};

/// What an environment knows that its sensors do not tell: for analysis and metrics, never for a
/// controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Each arm's joint angles, rates and actuator states (arm 1 = left first).
    pub arms: [ArmState; 2],
    /// The object's pose and twist.
    pub object: ObjectState,
    /// ^{Ti}F: the wrench arm i applies to the object at {Ti}, in {Ti} axes, [f; m].
    pub grasp_wrenches: [Wrench; 2],
    /// The object's contact with the world's supports ([`Contact::NONE`] for an engine without).
    pub contact: Contact,
}

/// The held object's contact with the supports of the world (a table it rests on).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The normal forces the supports apply to the object, summed over the contact points (N).
    pub normal_force: f64,
    /// The friction forces they apply to it, their magnitudes summed over the contacts (N).
    pub friction_force: f64,
    /// Signed distance from the object to the nearest support (m): negative while they overlap,
    /// infinite in a world without supports.
    pub gap: f64,
}

impl Contact {
    /// No support, no contact.
    pub const NONE: Contact = Contact {
        normal_force: 0.0,
        friction_force: 0.0,
        gap: f64::INFINITY,
    };
}

impl Truth {
    /// The state part of the truth (what [`Environment::set_state`] takes).
    pub fn state(&self) -> PlantState {
        PlantState {
            arms: self.arms,
            object: self.object,
        }
    }
}

/// A named physical parameter of the environment that can change mid-run (a fault, a second
/// load). Every engine implements each of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Parameter {
    /// The supply pressure p_S of every valve of both arms (Pa, absolute).
    SupplyPressure(f64),
    /// The flow gain of one valve: its four edges' flow coefficients at `factor` × the values the
    /// environment was built with (1 restores them).
    ValveFlowGain {
        /// 0 = left, 1 = right.
        arm: usize,
        /// 0..7.
        joint: usize,
        /// Factor on the built coefficients (≥ 0).
        factor: f64,
    },
    /// The held object's mass, centre of mass and inertia, described in {O}.
    Object(RigidBody),
}

/// What the closed loop needs of a dual-arm environment.
pub trait Environment: Send + Sync {
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// The period over which [`Environment::step`] holds its commands (s).
    fn control_period(&self) -> f64;
    /// The sensors at the current time.
    fn measurements(&self) -> Measurements;
    /// Holds `commands` over one control period.
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError>;
    /// The truth at the current time.
    fn truth(&self) -> Truth;
    /// Replaces the state (checked: an error names the field at fault) and the time.
    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError>;
    /// Changes a named parameter from now on (checked: an error names it).
    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError>;
    /// The engine itself, for what only it offers (the exact plant's closure residuals, say).
    fn as_any(&self) -> &dyn std::any::Any;
    /// A copy of the whole environment: state, time, parameters, held commands, the sensors'
    /// noise generators and whatever the engine caches, so that the copy and the original step
    /// on bit for bit alike (a run's snapshot holds one).
    fn boxed_clone(&self) -> Box<dyn Environment>;
    /// Replaces the state mid-run (checked as [`Environment::set_state`]), keeping everything
    /// else: the time and its count of periods, the parameters, the held commands and the
    /// noise generators. The readings are taken again of the new state with the noise this
    /// period drew (the same draw, not the next), so that a perturbed state differs from the
    /// original in its state alone. [`Environment::set_state`] is the other operation, a restart:
    /// it sets the time anew and draws new noise.
    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError>;
    /// Visits every value that decides the environment's future beyond its construction from
    /// the scenario, as exact bits ([`dualarm_model::bits`]), then computes again what follows
    /// from them (on a visit that loads them: the environment continues as the one they were
    /// saved from). An engine whose state cannot be saved refuses, naming `plant.engine` (the
    /// default).
    fn visit_bits(&mut self, _v: &mut dyn BitsVisitor) -> Result<(), PlantError> {
        Err(PlantError::InvalidInput {
            field: "plant.engine",
            requirement: "an engine whose state can be saved (\"exact\") to resume a run",
        })
    }
}

/// A boxed environment copies through [`Environment::boxed_clone`], so that a run over one
/// (the closed loop's default) can be cloned whole.
impl Clone for Box<dyn Environment> {
    fn clone(&self) -> Self {
        (**self).boxed_clone()
    }
}

impl<E: Environment + ?Sized + 'static> Environment for Box<E> {
    fn time(&self) -> f64 {
        (**self).time()
    }
    fn control_period(&self) -> f64 {
        (**self).control_period()
    }
    fn measurements(&self) -> Measurements {
        (**self).measurements()
    }
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        (**self).step(commands)
    }
    fn truth(&self) -> Truth {
        (**self).truth()
    }
    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
        (**self).set_state(state, time)
    }
    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        (**self).set_parameter(parameter)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        (**self).as_any()
    }
    fn boxed_clone(&self) -> Box<dyn Environment> {
        (**self).boxed_clone()
    }
    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError> {
        (**self).replace_state(state)
    }
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), PlantError> {
        (**self).visit_bits(v)
    }
}

/// Applies an actuator parameter (supply pressure, or the flow gain of joint `joint`'s valve) to
/// one arm's `actuators`, whose valves were built with the flow coefficients `built`; other
/// parameters are left to the caller. Checked first: nothing changes when it is refused.
pub fn set_actuator_parameter(
    actuators: &mut [JointActuator; DOF],
    built: &[Edges; DOF],
    parameter: &Parameter,
) -> Result<(), PlantError> {
    match *parameter {
        Parameter::SupplyPressure(p) => {
            if actuators
                .iter()
                .any(|a| p <= a.model.supply.return_pressure)
            {
                return Err(PlantError::InvalidInput {
                    field: "supply_pressure",
                    requirement: "above the return pressure",
                });
            }
            for a in actuators.iter_mut() {
                a.model.supply.supply_pressure = p;
            }
        }
        Parameter::ValveFlowGain { joint, factor, .. } => {
            let e = built[joint];
            actuators[joint].model.valve.flow = Edges {
                p1: factor * e.p1,
                n1: factor * e.n1,
                p2: factor * e.p2,
                n2: factor * e.n2,
            };
        }
        Parameter::Object(_) => {}
    }
    Ok(())
}

/// Applies an actuator parameter to both arms of `model` (whose valves were built with the flow
/// coefficients `built`): the supply pressure both arms share, or one valve's flow gain. The
/// object's parameters are left to the caller. Checked first: nothing changes when it is refused.
pub fn set_machine_actuator_parameter(
    model: &mut PlantModel,
    built: &[[Edges; DOF]; 2],
    parameter: &Parameter,
) -> Result<(), PlantError> {
    match *parameter {
        Parameter::SupplyPressure(_) => {
            // Both arms share one supply: set on copies, so that a refusal changes nothing.
            let mut actuators = [0, 1].map(|i| model.arms[i].actuators);
            for (a, built) in actuators.iter_mut().zip(built) {
                set_actuator_parameter(a, built, parameter)?;
            }
            for (arm, a) in model.arms.iter_mut().zip(actuators) {
                arm.actuators = a;
            }
            Ok(())
        }
        Parameter::ValveFlowGain { arm, .. } => {
            set_actuator_parameter(&mut model.arms[arm].actuators, &built[arm], parameter)
        }
        Parameter::Object(_) => Ok(()),
    }
}

/// Checks a parameter against what any engine can take, naming it.
pub fn check_parameter(parameter: &Parameter) -> Result<(), PlantError> {
    let invalid = |field, requirement| Err(PlantError::InvalidInput { field, requirement });
    match *parameter {
        Parameter::SupplyPressure(p) if !(p.is_finite() && p > 0.0) => {
            invalid("supply_pressure", "finite and > 0")
        }
        Parameter::ValveFlowGain { arm, joint, .. } if arm > 1 || joint >= DOF => {
            invalid("valve_flow_gain", "for an arm 0..2 and a joint 0..7")
        }
        Parameter::ValveFlowGain { factor, .. } if !(factor.is_finite() && factor >= 0.0) => {
            invalid("valve_flow_gain", "finite and >= 0")
        }
        Parameter::Object(b)
            if !(b.mass.is_finite()
                && b.mass > 0.0
                && b.com.iter().all(|x| x.is_finite())
                && b.inertia.iter().all(|x| x.is_finite())
                && b.inertia == b.inertia.transpose()
                && b.inertia.cholesky().is_some()) =>
        {
            invalid(
                "object",
                "a finite mass > 0 and a symmetric positive definite inertia",
            )
        }
        _ => Ok(()),
    }
}

/// The rigid closed chain of this crate.
#[derive(Clone, Debug)]
pub struct RigidPlant {
    model: PlantModel,
    /// The object's terms of `model`, renewed when the object changes.
    object_terms: ObjectTerms,
    x: StateVector,
    start_time: f64,
    steps: u64,
    outputs: PlantOutputs,
    /// The state rates at `x` under `last_commands`, from the evaluation of `outputs`.
    rates: StateVector,
    last_commands: ValveCommands,
    sensors: SensorModel,
    noise: NoiseSource,
    /// The noise generator as it was before `measured` drew from it, for
    /// [`Environment::replace_state`] to draw the same noise again.
    noise_before: NoiseSource,
    measured: Measurements,
    /// Each valve's flow coefficients as built, which [`Parameter::ValveFlowGain`] scales.
    built_flows: [[Edges; DOF]; 2],
    /// The integrator's scratch, kept so that no period clears it anew.
    workspace: Workspace,
}

impl RigidPlant {
    /// A plant at `state`, time 0, valves closed, with ideal sensors.
    pub fn new(model: PlantModel, state: &PlantState) -> Result<Self, PlantError> {
        Self::with_sensors(model, state, SensorModel::default())
    }

    /// A plant whose sensors have the noise and biases of `sensors`.
    pub fn with_sensors(
        model: PlantModel,
        state: &PlantState,
        sensors: SensorModel,
    ) -> Result<Self, PlantError> {
        let x = state.to_vector();
        let closed = [[0.0; 7]; 2];
        let (rates, outputs) = derivative(&model, &x, &closed, true)?;
        let mut noise = NoiseSource::new(sensors.seed);
        let noise_before = noise.clone();
        let measured =
            sensors.corrupt(&measure(&model, state, &outputs.grasp_wrenches), &mut noise);
        let built_flows = [0, 1].map(|i| model.arms[i].actuators.map(|a| a.model.valve.flow));
        Ok(Self {
            built_flows,
            object_terms: ObjectTerms::new(&model.object)?,
            model,
            x,
            start_time: 0.0,
            steps: 0,
            outputs,
            rates,
            last_commands: closed,
            sensors,
            noise,
            noise_before,
            measured,
            workspace: Workspace::default(),
        })
    }

    fn sample(&mut self) {
        self.sample_at(None);
    }

    /// Reads the sensors at the current state, with its cylinder `triangles` where the caller has
    /// them.
    fn sample_at(&mut self, triangles: Option<&[[TriangleState; CYLINDERS]; 2]>) {
        self.noise_before = self.noise.clone();
        let s = PlantState::from_vector(&self.x);
        let wrist = &self.outputs.grasp_wrenches;
        let ideal = match triangles {
            Some(t) => measure_at(&self.model, &s, wrist, t),
            None => measure(&self.model, &s, wrist),
        };
        self.measured = self.sensors.corrupt(&ideal, &mut self.noise);
    }

    /// The constant description.
    pub fn model(&self) -> &PlantModel {
        &self.model
    }

    /// Wrenches, torques, accelerations and closure residuals at the current state.
    pub fn outputs(&self) -> &PlantOutputs {
        &self.outputs
    }

    /// The grasp wrenches without the Baumgarte terms, to measure those terms' share.
    pub fn unstabilised_outputs(&self) -> Result<PlantOutputs, PlantError> {
        derivative(&self.model, &self.x, &self.last_commands, false).map(|(_, o)| o)
    }
}

impl Environment for RigidPlant {
    fn time(&self) -> f64 {
        // Counted in periods, so that 12 000 steps do not accumulate rounding.
        self.start_time + self.steps as f64 * self.model.settings.control_period
    }

    fn control_period(&self) -> f64 {
        self.model.settings.control_period
    }

    fn measurements(&self) -> Measurements {
        self.measured
    }

    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        let s = &self.model.settings;
        let dynamics = Dynamics::prepared(&self.model, &self.object_terms);
        let mut k1 = dynamics.rates_under(&self.x, &self.rates, commands);
        let ws = &mut self.workspace;
        let x = *dynamics.advance_from(&self.x, &k1, commands, s.control_period, s.substeps, ws)?;
        // The read's rates into k1's buffer, free now: an error leaves the plant as it was.
        dynamics.evaluate_in(&x, commands, &mut ws.eval, &mut k1, true)?;
        // The read's own triangles give the strokes: its evaluation at x just solved them.
        let triangles = ws.eval.positions.triangles();
        self.x = x;
        self.rates = k1;
        self.outputs = ws.eval.outputs;
        self.last_commands = *commands;
        self.steps += 1;
        self.sample_at(Some(&triangles));
        Ok(())
    }

    fn truth(&self) -> Truth {
        let s = PlantState::from_vector(&self.x);
        Truth {
            arms: s.arms,
            object: s.object,
            grasp_wrenches: self.outputs.grasp_wrenches,
            contact: Contact::NONE,
        }
    }

    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
        state.check()?;
        if !time.is_finite() {
            return Err(PlantError::InvalidInput {
                field: "time",
                requirement: "finite",
            });
        }
        let x = state.to_vector();
        let (rates, outputs) = derivative(&self.model, &x, &self.last_commands, true)?;
        self.x = x;
        self.rates = rates;
        self.outputs = outputs;
        self.start_time = time;
        self.steps = 0;
        self.sample();
        Ok(())
    }

    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        check_parameter(&parameter)?;
        set_machine_actuator_parameter(&mut self.model, &self.built_flows, &parameter)?;
        if let Parameter::Object(body) = parameter {
            let mut object = self.model.object;
            object.body = body;
            self.object_terms = ObjectTerms::new(&object)?;
            self.model.object = object;
        }
        // The rates and outputs of the current state follow the new parameters.
        let (rates, outputs) = derivative(&self.model, &self.x, &self.last_commands, true)?;
        self.rates = rates;
        self.outputs = outputs;
        if let Parameter::SupplyPressure(_) = parameter {
            // The transducer reads the new supply at once, with the period's own noise: the
            // readings a resumed run takes of the restored parameters.
            self.noise = self.noise_before.clone();
            self.sample();
        }
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn boxed_clone(&self) -> Box<dyn Environment> {
        Box::new(self.clone())
    }

    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError> {
        state.check()?;
        let x = state.to_vector();
        let (rates, outputs) = derivative(&self.model, &x, &self.last_commands, true)?;
        self.x = x;
        self.rates = rates;
        self.outputs = outputs;
        self.noise = self.noise_before.clone();
        self.sample();
        Ok(())
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), PlantError> {
        visit_f64s(v, &|| "plant.x".into(), self.x.as_mut_slice());
        visit_f64(v, &|| "plant.start_time".into(), &mut self.start_time);
        v.word(&|| "plant.steps".into(), &mut self.steps);
        visit_f64s(
            v,
            &|| "plant.last_commands".into(),
            self.last_commands.as_flattened_mut(),
        );
        self.noise_before.visit_bits(v, "plant.noise");
        // The parameters a fault changes mid-run (Environment::set_parameter).
        for (i, arm) in self.model.arms.iter_mut().enumerate() {
            visit_actuator_parameters(v, &format!("plant.arm{}", i + 1), &mut arm.actuators);
        }
        let body = &mut self.model.object.body;
        visit_f64(v, &|| "plant.object.mass".into(), &mut body.mass);
        visit_f64s(v, &|| "plant.object.com".into(), body.com.as_mut_slice());
        visit_f64s(
            v,
            &|| "plant.object.inertia".into(),
            body.inertia.as_mut_slice(),
        );
        // What a step leaves computed from the state, computed again as the step computes it.
        self.object_terms = ObjectTerms::new(&self.model.object)?;
        (self.rates, self.outputs) = derivative(&self.model, &self.x, &self.last_commands, true)?;
        self.noise = self.noise_before.clone();
        self.sample();
        Ok(())
    }
}

/// Visits the parameters of one arm's actuators that can change mid-run, as `{arm}.J{j}.…`:
/// the supply pressure and the valve's four flow coefficients.
pub(crate) fn visit_actuator_parameters(
    v: &mut dyn BitsVisitor,
    arm: &str,
    actuators: &mut [JointActuator; DOF],
) {
    for (j, a) in actuators.iter_mut().enumerate() {
        let n = j + 1;
        let m = &mut a.model;
        visit_f64(
            v,
            &|| format!("{arm}.J{n}.supply_pressure"),
            &mut m.supply.supply_pressure,
        );
        let e = &mut m.valve.flow;
        for (edge, x) in [
            ("p1", &mut e.p1),
            ("n1", &mut e.n1),
            ("p2", &mut e.p2),
            ("n2", &mut e.n2),
        ] {
            visit_f64(v, &|| format!("{arm}.J{n}.flow.{edge}"), x);
        }
    }
}
