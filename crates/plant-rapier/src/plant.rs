//! [`RapierPlant`]: the environment contract kept by the rapier world.

use crate::settings::RapierSettings;
use crate::surroundings::Surroundings;
use crate::world::World;
use dualarm_hydraulics::ActuatorState;
use dualarm_hydraulics::SpoolMotion;
use dualarm_hydraulics::integrate::rk4_step;
use dualarm_hydraulics::valve::Edges;
use dualarm_model::{DOF, Measurements, ValveCommands, Wrench};
use dualarm_plant::environment::{
    Contact, Environment, Parameter, Truth, check_parameter, set_machine_actuator_parameter,
};
use dualarm_plant::error::PlantError;
use dualarm_plant::model::{Grasp, PlantModel};
use dualarm_plant::sensors::{NoiseSource, SensorModel, measure};
use dualarm_plant::state::{ArmState, PlantState};

/// The dual-arm environment on rapier: [`Environment`] over a rapier world, the actuators'
/// states beside it. A clone copies the world's sets with their solver and contact history
/// (see `World`'s `Clone`).
#[derive(Clone)]
pub struct RapierPlant {
    model: PlantModel,
    settings: RapierSettings,
    world: World,
    /// The object's shape and the supports, from which a set state rebuilds the world.
    surroundings: Surroundings,
    /// Each actuator's pressures, spool and friction states (arm 1 first).
    actuators: [[ActuatorState; DOF]; 2],
    start_time: f64,
    periods: u64,
    /// rapier steps per control period.
    steps: usize,
    last_commands: ValveCommands,
    wrenches: [Wrench; 2],
    /// The supports' contact with the object over the last step.
    contact: Contact,
    sensors: SensorModel,
    noise: NoiseSource,
    /// The noise generator before `measured` drew from it, for [`Environment::replace_state`].
    noise_before: NoiseSource,
    measured: Measurements,
    built_flows: [[Edges; DOF]; 2],
    /// The valves' spool motions for the rapier step.
    spools: [[SpoolMotion; DOF]; 2],
}

/// Gauss–Seidel sweeps per substep of the step that reads a set state's grasp wrenches: enough
/// for the welds to converge within that one step (at 16 the `paper` hold reads within 0.1 %).
const PROBE_SWEEPS: usize = 100;

/// The stroke and stroke rate of every joint's actuator of both arms.
type Strokes = [[(f64, f64); DOF]; 2];

impl RapierPlant {
    /// A plant at `state`, time 0, valves closed. `model` is the machine with its cylinders
    /// lumped (`ArmModel::lumped`): a cylinder's barrel and rod as separate bodies would close
    /// loops a tree of reduced coordinates cannot hold, and a model that still has their masses
    /// is refused.
    pub fn new(
        model: PlantModel,
        state: &PlantState,
        sensors: SensorModel,
        settings: RapierSettings,
        surroundings: Surroundings,
    ) -> Result<Self, PlantError> {
        if !matches!(model.grasp, Grasp::Rigid) {
            return Err(PlantError::InvalidInput {
                field: "grasp.kind",
                requirement: "\"rigid\" on the rapier engine (its welds are fixed joints)",
            });
        }
        let steps = settings.steps_per_period(model.settings.control_period)?;
        // A tree cannot hold the barrels and rods: a model that still has them is not simulated
        // lighter without a word.
        if model.arms.iter().any(|a| {
            a.model
                .cylinders
                .iter()
                .any(|c| c.barrel.mass != 0.0 || c.rod.mass != 0.0)
        }) {
            return Err(PlantError::InvalidInput {
                field: "model.arms",
                requirement: "arms whose cylinders are lumped onto their links (ArmModel::lumped)",
            });
        }
        state.check()?;
        let q = [state.arms[0].q, state.arms[1].q];
        let world = World::new(&model, &q, &state.object, &settings, &surroundings);
        let built_flows = [0, 1].map(|i| model.arms[i].actuators.map(|a| a.model.valve.flow));
        let mut plant = Self {
            steps,
            world,
            actuators: [state.arms[0].actuators, state.arms[1].actuators],
            spools: Default::default(),
            start_time: 0.0,
            periods: 0,
            last_commands: [[0.0; DOF]; 2],
            wrenches: [Wrench::zeros(); 2],
            contact: Contact::NONE,
            noise: NoiseSource::new(sensors.seed),
            noise_before: NoiseSource::new(sensors.seed),
            sensors,
            measured: Measurements {
                q,
                strokes: [[0.0; DOF]; 2],
                pressures: [[[0.0; 2]; DOF]; 2],
                wrist: [Wrench::zeros(); 2],
                supply: 0.0,
            },
            built_flows,
            settings,
            surroundings,
            model,
        };
        plant.set_state(state, 0.0)?;
        Ok(plant)
    }

    /// The constant description (with the cylinders lumped).
    pub fn model(&self) -> &PlantModel {
        &self.model
    }

    /// The step and solver settings.
    pub fn settings(&self) -> &RapierSettings {
        &self.settings
    }

    fn strokes(&self) -> Strokes {
        std::array::from_fn(|i| {
            let (q, qd) = self.world.joints(i);
            std::array::from_fn(|j| {
                let (x, xd, _) = self.model.arms[i].stroke(j, q[j], qd[j]);
                (x, xd)
            })
        })
    }

    /// One rapier step under `commands`: the actuators' forces at the step's start act over it;
    /// then their states advance by one RK4 step, the stroke and its rate linear in time between
    /// the step's ends, the spool's states exact ([`SpoolMotion`]).
    fn substep(&mut self, commands: &ValveCommands, start: &Strokes) -> Strokes {
        let h = self.settings.step;
        for i in 0..2 {
            let setup = &self.model.arms[i];
            let net: [f64; DOF] = std::array::from_fn(|j| {
                let (x, xd) = start[i][j];
                setup.actuators[j]
                    .model
                    .derivative(&self.actuators[i][j], x, xd, commands[i][j])
                    .forces
                    .net()
            });
            self.world.apply_actuators(i, setup, &net);
        }
        self.world.step();
        let end = self.strokes();
        for i in 0..2 {
            for j in 0..DOF {
                let actuator = &self.model.arms[i].actuators[j].model;
                let motion = &mut self.spools[i][j];
                motion.refit(&actuator.valve, h);
                let path = motion.path(&self.actuators[i][j].spool, commands[i][j]);
                let ((x0, xd0), (x1, xd1)) = (start[i][j], end[i][j]);
                let rates = |y: &[f64; ActuatorState::LEN], s: f64| {
                    let d = actuator.derivative(
                        &ActuatorState::from_array(y),
                        x0 + s * (x1 - x0),
                        xd0 + s * (xd1 - xd0),
                        commands[i][j],
                    );
                    d.rates.to_array()
                };
                let mut y = self.actuators[i][j].to_array();
                let spool = |y: &mut [f64; ActuatorState::LEN], s: f64| {
                    path.at(s).write(&mut y[ActuatorState::SPOOL..]);
                };
                rk4_step(&mut y, h, rates, spool);
                self.actuators[i][j] = ActuatorState::from_array(&y);
            }
        }
        end
    }

    fn arm_state(&self, i: usize) -> ArmState {
        let (q, qd) = self.world.joints(i);
        ArmState {
            q,
            qd,
            actuators: self.actuators[i],
        }
    }

    fn state(&self) -> PlantState {
        PlantState {
            arms: [self.arm_state(0), self.arm_state(1)],
            object: self.world.object(),
        }
    }

    fn sample(&mut self) {
        self.noise_before = self.noise.clone();
        let ideal = measure(&self.model, &self.state(), &self.wrenches);
        self.measured = self.sensors.corrupt(&ideal, &mut self.noise);
    }

    /// The grasp wrenches at the current state, read from the welds' impulses of one step taken
    /// under the last commands with [`PROBE_SWEEPS`] solver sweeps, the state put back after it.
    /// A run's own steps settle the welds over the steps before (each starts from the motion
    /// the last one left); a state set from outside has no such history. rapier finishes its
    /// set-up in its first step, which is therefore taken and undone first.
    fn probe_wrenches(&mut self, state: &PlantState) {
        let commands = self.last_commands;
        let start = self.strokes();
        self.world.set_pgs_iterations(PROBE_SWEEPS);
        for _ in 0..2 {
            self.substep(&commands, &start);
            self.wrenches = [self.world.grasp_wrench(0), self.world.grasp_wrench(1)];
            self.contact = self.world.contact();
            self.put(state);
        }
        self.world.set_pgs_iterations(self.settings.pgs_iterations);
    }

    fn put(&mut self, state: &PlantState) {
        for (i, arm) in state.arms.iter().enumerate() {
            self.world.set_joints(i, &arm.q, &arm.qd);
            self.actuators[i] = arm.actuators;
        }
        self.world
            .set_object(&state.object, &self.model.object.body);
    }
}

impl Environment for RapierPlant {
    fn time(&self) -> f64 {
        self.start_time + self.periods as f64 * self.model.settings.control_period
    }

    fn control_period(&self) -> f64 {
        self.model.settings.control_period
    }

    fn measurements(&self) -> Measurements {
        self.measured
    }

    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        let mut strokes = self.strokes();
        for _ in 0..self.steps {
            strokes = self.substep(commands, &strokes);
        }
        self.wrenches = [self.world.grasp_wrench(0), self.world.grasp_wrench(1)];
        self.contact = self.world.contact();
        self.last_commands = *commands;
        self.periods += 1;
        let state = self.state();
        if state.check().is_err()
            || self
                .wrenches
                .iter()
                .any(|w| !w.iter().all(|v| v.is_finite()))
        {
            return Err(PlantError::NonFinite);
        }
        self.sample();
        Ok(())
    }

    fn truth(&self) -> Truth {
        let s = self.state();
        Truth {
            arms: s.arms,
            object: s.object,
            grasp_wrenches: self.wrenches,
            contact: self.contact,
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
        // A fresh world: no solver or contact history survives, so a rewound plant runs as a new
        // one would, bit for bit.
        let q = [state.arms[0].q, state.arms[1].q];
        self.world = World::new(
            &self.model,
            &q,
            &state.object,
            &self.settings,
            &self.surroundings,
        );
        self.put(state);
        self.start_time = time;
        self.periods = 0;
        self.probe_wrenches(state);
        self.sample();
        Ok(())
    }

    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        check_parameter(&parameter)?;
        set_machine_actuator_parameter(&mut self.model, &self.built_flows, &parameter)?;
        if let Parameter::Object(body) = parameter {
            self.model.object.body = body;
            // The object's body takes the new mass properties, keeping its pose and motion; the
            // wrenches and readings follow them at once, as the exact engine's do.
            let state = self.state();
            self.put(&state);
            self.probe_wrenches(&state);
            self.sample();
        }
        if let Parameter::SupplyPressure(_) = parameter {
            // The transducer reads the new supply at once, with the period's own noise.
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

    /// The state goes into the current world, which keeps its solver and contact history; the
    /// grasp wrenches and the contact stay the last step's until the next step (rapier knows
    /// them from a step's impulses only, and a probe step as [`Environment::set_state`] takes
    /// would change that history).
    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError> {
        state.check()?;
        self.put(state);
        self.noise = self.noise_before.clone();
        self.sample();
        Ok(())
    }
}
