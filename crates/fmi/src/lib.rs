//! FMI 2.0 co-simulation FMUs of the dual-arm machine: the environment (the plant FMU,
//! [`plant`]) and each dual-arm controller (the controller FMU, [`controller`]), built from a
//! scenario, so that an FMI tool (Simulink, OpenModelica, fmpy) runs our exact closed chain
//! or our controller without Python.
//!
//! One shared library serves both: its `fmi2…` functions ([`ffi`], the C API of FMI 2.0 §2.1 and
//! §4) read the FMU's `resources/` (`fmu.toml`: which FMU; `scenario.toml`: the resolved
//! scenario) when instantiated, and build the slave there. [`Fmu`] is the same slave on the Rust
//! side, whose [`Fmu::model_description`] the Python package writes into the archive: the
//! description and the value references come from one variable list ([`variables`]).
//!
//! The FMU counts its own control periods: a step is any whole number of them (time is the
//! start time plus the periods stepped, as the environment counts it), any other is refused
//! with `fmi2Error` and a logged message naming the step.

pub mod controller;
pub mod description;
#[cfg(feature = "c-api")]
pub mod ffi;
pub mod plant;
pub mod variables;

use dualarm_model::bits::BitsVisitor;
use dualarm_sim::Scenario;
use dualarm_sim::setup::Setup;
use variables::{Causality, Declarations, GroupVisitor, Values, Variable, Writes};

/// What an FMU's slave does, whichever it is.
pub trait Slave: Send {
    /// Its period (s): a communication step is a whole number of them.
    fn control_period(&self) -> f64;
    /// Visits every port in value-reference order, each group with its causality: the inputs
    /// and the parameters as held (a visit may write them), the outputs as computed now.
    fn visit(&mut self, v: &mut GroupVisitor<'_>);
    /// The warnings its steps raised since the last call, for the importer's logger (the
    /// controller FMU's sensor monitor: each flag as it is raised).
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// The interval its inputs are clipped to, if any.
    fn input_range(&self) -> Option<(f64, f64)> {
        None
    }
    /// Its variables in value-reference order (time, the independent one, follows them).
    fn variables(&mut self) -> Vec<Variable> {
        let mut out = Vec::new();
        let inputs = self.input_range();
        self.visit(&mut |causality, group| {
            let range = if causality == Causality::Input {
                inputs
            } else {
                None
            };
            group(&mut Declarations {
                out: &mut out,
                causality,
                range,
            })
        });
        out
    }
    /// Every variable's value now, in the same order.
    fn values(&mut self, out: &mut Vec<f64>) {
        out.clear();
        self.visit(&mut |_, group| group(&mut Values(out)));
    }
    /// Sets inputs or parameters, as (value reference, value) pairs.
    fn set(&mut self, values: &[(usize, f64)]) {
        let mut w = Writes { values, seen: 0 };
        self.visit(&mut |_, group| group(&mut w));
    }
    /// Ends the initialisation: applies the parameters (an error is the scenario's message).
    fn initialize(&mut self) -> Result<(), String>;
    /// One control period.
    fn tick(&mut self) -> Result<(), String>;
    /// A copy in its current state (an FMU state).
    fn boxed_clone(&self) -> Box<dyn Slave>;
    /// Visits every value that decides its future as exact bits ([`dualarm_model::bits`]).
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), String>;
    /// The set-up it was built from.
    fn setup(&self) -> &Setup;
}

/// Which FMU: the plant, or a dual-arm controller by its registry name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Role {
    /// The environment.
    Plant,
    /// The controller of this name (`cmc`, `pc`, `pc-adaptive`).
    Controller(String),
}

impl Role {
    /// The binary's name: `dualarm_plant`, `dualarm_cmc`, `dualarm_pc_adaptive`.
    pub fn model_identifier(&self) -> String {
        match self {
            Role::Plant => "dualarm_plant".into(),
            Role::Controller(name) => format!("dualarm_{}", name.replace('-', "_")),
        }
    }

    /// The role as `resources/fmu.toml` states it.
    pub fn to_toml(&self) -> String {
        match self {
            Role::Plant => "role = \"plant\"\n".into(),
            Role::Controller(name) => format!("role = \"controller\"\ncontroller = {name:?}\n"),
        }
    }

    /// The role `resources/fmu.toml` states.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let table: toml::Table = text
            .parse()
            .map_err(|e| format!("resources/fmu.toml: {e}"))?;
        match table.get("role").and_then(|v| v.as_str()) {
            Some("plant") => Ok(Role::Plant),
            Some("controller") => table
                .get("controller")
                .and_then(|v| v.as_str())
                .map(|c| Role::Controller(c.into()))
                .ok_or_else(|| "resources/fmu.toml: controller: must name the controller".into()),
            _ => Err("resources/fmu.toml: role: must be \"plant\" or \"controller\"".into()),
        }
    }
}

/// An FMU's slave with what its model description states.
pub struct Fmu {
    /// Which FMU.
    pub role: Role,
    /// The scenario's name.
    pub scenario_name: String,
    /// The scenario's duration (s).
    pub duration: f64,
    /// The slave.
    pub slave: Box<dyn Slave>,
    /// Its variables, in value-reference order.
    pub variables: Vec<Variable>,
}

impl Fmu {
    /// The FMU `role` of `scenario`; the error names the scenario key or the controller at fault.
    pub fn new(role: Role, scenario: Scenario) -> Result<Self, String> {
        let scenario_name = scenario.spec.meta.name.clone();
        let duration = scenario.spec.trajectory.duration;
        let mut slave: Box<dyn Slave> = match &role {
            Role::Plant => Box::new(plant::PlantFmu::new(scenario)?),
            Role::Controller(name) => Box::new(controller::ControllerFmu::new(scenario, name)?),
        };
        let variables = slave.variables();
        Ok(Self {
            role,
            scenario_name,
            duration,
            slave,
            variables,
        })
    }

    /// The FMU as its resources describe it: `fmu.toml` and `scenario.toml`'s texts.
    pub fn from_resources(role: &str, scenario: &str) -> Result<Self, String> {
        let role = Role::from_toml(role)?;
        let scenario = Scenario::from_toml(scenario, None)
            .map_err(|e| format!("resources/scenario.toml: {e}"))?;
        Self::new(role, scenario)
    }

    fn header(&self) -> (String, String, String) {
        let (what, description) = match &self.role {
            Role::Plant => (
                "plant".to_string(),
                "The dual-arm hydraulic environment (exact engine): valve commands in, sensor \
                 readings and the truth out"
                    .to_string(),
            ),
            Role::Controller(name) => (
                format!("controller {name}"),
                format!(
                    "The dual-arm controller {name}: sensor readings in (the plant FMU's output \
                     names), valve commands and estimates out"
                ),
            ),
        };
        (
            format!("dualarm {what}, scenario {}", self.scenario_name),
            self.role.model_identifier(),
            description,
        )
    }

    fn with_header<T>(&self, f: impl FnOnce(&description::Header<'_>) -> T) -> T {
        let (model_name, model_identifier, description) = self.header();
        f(&description::Header {
            model_name: &model_name,
            model_identifier: &model_identifier,
            description: &description,
            version: env!("CARGO_PKG_VERSION"),
            step_size: self.slave.control_period(),
            stop_time: self.duration,
        })
    }

    /// The GUID of its model description ([`description::guid`]).
    pub fn guid(&self) -> String {
        self.with_header(|h| description::guid(h, &self.variables))
    }

    /// Its `modelDescription.xml`.
    pub fn model_description(&self) -> String {
        let guid = self.guid();
        self.with_header(|h| description::model_description(h, &self.variables, &guid))
    }
}
