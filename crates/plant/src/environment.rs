//! The plant behind a small interface: valve commands in, measurements out, state get and set.
//! A second physics engine implements the same trait without touching the controller or the loop.

use crate::dynamics::{Dynamics, PlantError, PlantOutputs, derivative};
use crate::model::PlantModel;
use crate::sensors::{NoiseSource, SensorModel, measure};
use crate::state::{PlantState, StateVector};
use dualarm_model::{Measurements, ValveCommands, Wrench};

/// What the closed loop needs of a dual-arm environment.
pub trait Environment {
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// The sensors at the current time.
    fn measurements(&self) -> Measurements;
    /// Holds `commands` over one control period.
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError>;
    /// The full true state (for analysis, never for the controller).
    fn state(&self) -> PlantState;
    /// Replaces the state.
    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError>;
    /// The true wrench ^{Ti}F that arm i applies to the object, at {Ti}, in {Ti} axes (for
    /// analysis and the metrics, never for the controller, which reads the wrist sensors).
    fn grasp_wrenches(&self) -> [Wrench; 2];
}

/// The rigid closed chain of this crate.
#[derive(Clone, Debug)]
pub struct RigidPlant {
    model: PlantModel,
    x: StateVector,
    start_time: f64,
    steps: u64,
    outputs: PlantOutputs,
    /// The state rates at `x` under `last_commands`, from the evaluation of `outputs`.
    rates: StateVector,
    last_commands: ValveCommands,
    sensors: SensorModel,
    noise: NoiseSource,
    measured: Measurements,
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
        let measured = sensors.corrupt(&measure(&model, state, &outputs), &mut noise);
        Ok(Self {
            model,
            x,
            start_time: 0.0,
            steps: 0,
            outputs,
            rates,
            last_commands: closed,
            sensors,
            noise,
            measured,
        })
    }

    fn sample(&mut self) {
        let ideal = measure(
            &self.model,
            &PlantState::from_vector(&self.x),
            &self.outputs,
        );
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

    fn measurements(&self) -> Measurements {
        self.measured
    }

    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        let s = &self.model.settings;
        let dynamics = Dynamics::new(&self.model)?;
        let k1 = dynamics.rates_under(&self.x, &self.rates, commands);
        let x = dynamics.advance_from(&self.x, &k1, commands, s.control_period, s.substeps)?;
        let (rates, outputs) = dynamics.derivative(&x, commands, true)?;
        self.x = x;
        self.rates = rates;
        self.outputs = outputs;
        self.last_commands = *commands;
        self.steps += 1;
        self.sample();
        Ok(())
    }

    fn state(&self) -> PlantState {
        PlantState::from_vector(&self.x)
    }

    fn grasp_wrenches(&self) -> [Wrench; 2] {
        self.outputs.grasp_wrenches
    }

    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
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
}
