//! The plant FMU: the scenario's environment (on the engine `plant.engine` names, faults
//! included) stepped one control period per tick, its valve commands held over it
//! ([`Environment::step`]), as the closed loop steps it ([`dualarm_sim::dual_arm_run`]) with the
//! importer's commands in the controller's place. An engine whose state cannot be saved (rapier)
//! refuses to serialise its FMU state, naming `plant.engine`.
//!
//! Inputs: the 14 valve commands. Outputs: what the sensors read
//! ([`variables::visit_readings`]), then the truth: the object's pose and twist, the true grasp
//! wrenches ^{Ti}F, the internal wrench η of eq. (12) and its excess over the minimum-contact
//! share, η − η_opt (eq. 26; Table II's internal force and moment), as the run's log computes
//! them. Parameters: the object's mass and centre of mass (scenario keys, so that a value the
//! scenario refuses is refused with its message) and the supply pressure
//! ([`Parameter::SupplyPressure`]).

use crate::Slave;
use crate::variables::{
    self, Causality, GroupVisitor, Port, Ports, visit_axes, visit_valves, visit_wrench,
};
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_f64s};
use dualarm_model::internal_force::{Weight, internal_wrench, net_wrench, optimal_internal_map};
use dualarm_model::spatial::quaternion_wxyz;
use dualarm_model::{COMMAND_RANGE, DOF, ValveCommands};
use dualarm_plant::environment::{Environment, Parameter};
use dualarm_sim::Scenario;
use dualarm_sim::scenario::keys::KEYS;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::environment;
use nalgebra::{Matrix6, SVector};

/// The declared parameters' values.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Parameters {
    /// `object.mass` (kg).
    mass: f64,
    /// `object.com` (m, in {O}).
    com: [f64; 3],
    /// The supply pressure p_S of every valve (Pa).
    supply_pressure: f64,
}

impl Parameters {
    fn of(setup: &Setup) -> Self {
        let model = setup.plant();
        let body = &model.object.body;
        Self {
            mass: body.mass,
            com: body.com.into(),
            supply_pressure: model.arms[0].actuators[0].model.supply.supply_pressure,
        }
    }
}

/// The meaning and unit of a scenario key, from the key table.
fn key(path: &str) -> (&'static str, &'static str) {
    KEYS.iter()
        .find(|k| k.path == path)
        .map_or(("1", ""), |k| (k.unit, k.meaning))
}

/// Visits the parameters: `object.mass`, `object.com.x` … `z`, `supply_pressure`.
fn visit_parameters(p: &mut dyn Ports, values: &mut Parameters) {
    let (unit, meaning) = key("object.mass");
    p.port(
        &|| Port {
            name: "object.mass".into(),
            unit: if unit == "kg" { "kg" } else { "1" },
            description: format!("The object's mass (scenario key object.mass): {meaning}"),
        },
        &mut values.mass,
    );
    let (_, meaning) = key("object.com");
    visit_axes(
        p,
        "object.com",
        &["x", "y", "z"],
        "m",
        &format!("The object's centre of mass (scenario key object.com): {meaning}"),
        &mut values.com,
    );
    p.port(
        &|| Port {
            name: "supply_pressure".into(),
            unit: "Pa",
            description: "Supply pressure p_S of every valve of both arms (Pa, absolute; the \
                          actuators' circuit parameter supply_pressure)"
                .into(),
        },
        &mut values.supply_pressure,
    );
}

/// The truth a tick's outputs show beyond the readings, as the run's log computes it.
#[derive(Clone, Copy, Debug, Default)]
struct TruthPorts {
    position: [f64; 3],
    quaternion: [f64; 4],
    velocity: [f64; 3],
    angular_velocity: [f64; 3],
    grasp: [[f64; 6]; 2],
    eta: [f64; 6],
    eta_excess: [f64; 6],
}

fn visit_truth(p: &mut dyn Ports, t: &mut TruthPorts) {
    let xyz = ["x", "y", "z"];
    visit_axes(
        p,
        "object.position",
        &xyz,
        "m",
        "True position of the object frame {O}, world axes",
        &mut t.position,
    );
    visit_axes(
        p,
        "object.quaternion",
        &["w", "x", "y", "z"],
        "1",
        "True orientation of {O}, unit quaternion (w, x, y, z), world axes",
        &mut t.quaternion,
    );
    visit_axes(
        p,
        "object.velocity",
        &xyz,
        "m/s",
        "True linear velocity of {O}, {O} axes",
        &mut t.velocity,
    );
    visit_axes(
        p,
        "object.angular_velocity",
        &xyz,
        "rad/s",
        "True angular velocity of {O}, {O} axes",
        &mut t.angular_velocity,
    );
    for (i, g) in t.grasp.iter_mut().enumerate() {
        let n = i + 1;
        visit_wrench(
            p,
            &format!("arm{n}.grasp"),
            &format!("True wrench arm {n} applies to the object at {{T{n}}}, {{T{n}}} axes"),
            g,
        );
    }
    visit_wrench(
        p,
        "object.internal_wrench",
        "True internal wrench eta of eq. (12), {O} axes",
        &mut t.eta,
    );
    visit_wrench(
        p,
        "object.internal_wrench_excess",
        "eta - eta_opt: the internal wrench beyond the minimum-contact share of eq. (26), {O} \
         axes (Table II's internal force and moment)",
        &mut t.eta_excess,
    );
}

/// The plant FMU's model.
#[derive(Clone)]
pub struct PlantFmu {
    /// The scenario as the FMU's resources give it.
    scenario: Scenario,
    setup: Setup,
    plant: Box<dyn Environment>,
    /// The parameters as set (applied when the initialisation ends).
    parameters: Parameters,
    /// The parameters `plant` was built with.
    built: Parameters,
    commands: ValveCommands,
    grasp_u: [Matrix6<f64>; 2],
    eta_opt_map: Matrix6<f64>,
    stroke_units: [[&'static str; DOF]; 2],
}

impl PlantFmu {
    /// The plant of `scenario` at rest at its path's start, valves closed; the error names the
    /// scenario key at fault.
    pub fn new(scenario: Scenario) -> Result<Self, String> {
        let setup = Setup::build(&scenario).map_err(|e| e.to_string())?;
        let plant = environment(&setup).map_err(|e| e.to_string())?;
        let c = &scenario.spec.controller;
        let model = setup.plant();
        let grasp_u = [model.object.grasp_left.u(), model.object.grasp_right.u()];
        let weight = Weight::from_diagonal(&SVector::<f64, 12>::from(c.object.weight));
        let eta_opt_map = optimal_internal_map(&grasp_u[0], &grasp_u[1], &weight)
            .ok_or("controller.object.weight: W_eta must be symmetric positive definite")?;
        let parameters = Parameters::of(&setup);
        Ok(Self {
            stroke_units: variables::stroke_units(&setup),
            scenario,
            setup,
            plant,
            parameters,
            built: parameters,
            commands: [[0.0; DOF]; 2],
            grasp_u,
            eta_opt_map,
        })
    }

    fn truth_ports(&self) -> TruthPorts {
        let truth = self.plant.truth();
        let o = &truth.object;
        let [f1, f2] = truth.grasp_wrenches;
        let (u1, u2) = (&self.grasp_u[0], &self.grasp_u[1]);
        let eta = internal_wrench(u1, u2, &f1, &f2);
        let eta_opt = self.eta_opt_map * net_wrench(u1, u2, &f1, &f2);
        TruthPorts {
            position: o.position.into(),
            quaternion: quaternion_wxyz(&o.orientation.to_rotation_matrix()),
            velocity: [o.twist[0], o.twist[1], o.twist[2]],
            angular_velocity: [o.twist[3], o.twist[4], o.twist[5]],
            grasp: [f1.into(), f2.into()],
            eta: eta.into(),
            eta_excess: (eta - eta_opt).into(),
        }
    }
}

impl Slave for PlantFmu {
    /// Every port in value-reference order, each group with its causality: the inputs and the
    /// parameters as held (a visit may write them), the outputs as computed now.
    fn visit(&mut self, v: &mut GroupVisitor<'_>) {
        let mut m = self.plant.measurements();
        let mut truth = self.truth_ports();
        let units = self.stroke_units;
        let commands = &mut self.commands;
        v(Causality::Input, &mut |p| visit_valves(p, commands));
        v(Causality::Output, &mut |p| {
            variables::visit_readings(p, &units, &mut m)
        });
        v(Causality::Output, &mut |p| visit_truth(p, &mut truth));
        let parameters = &mut self.parameters;
        v(Causality::Parameter, &mut |p| {
            visit_parameters(p, parameters)
        });
    }

    fn input_range(&self) -> Option<(f64, f64)> {
        Some((-COMMAND_RANGE, COMMAND_RANGE))
    }

    fn control_period(&self) -> f64 {
        self.plant.control_period()
    }

    fn initialize(&mut self) -> Result<(), String> {
        let (p, built) = (self.parameters, self.built);
        if p.mass.to_bits() != built.mass.to_bits()
            || p.com.map(f64::to_bits) != built.com.map(f64::to_bits)
        {
            let number = |x: f64| toml::Value::Float(x);
            let overrides = [
                ("object.mass".to_string(), number(p.mass)),
                (
                    "object.com".to_string(),
                    toml::Value::Array(p.com.into_iter().map(number).collect()),
                ),
            ];
            let scenario = self
                .scenario
                .with_overrides(&overrides)
                .map_err(|e| e.to_string())?;
            let mut rebuilt = PlantFmu::new(scenario)?;
            rebuilt.parameters = p;
            rebuilt.commands = self.commands;
            *self = rebuilt;
        }
        if p.supply_pressure.to_bits() != self.built.supply_pressure.to_bits() {
            self.plant
                .set_parameter(Parameter::SupplyPressure(p.supply_pressure))
                .map_err(|e| e.to_string())?;
        }
        self.built = p;
        Ok(())
    }

    fn tick(&mut self) -> Result<(), String> {
        let commands = self
            .commands
            .map(|arm| arm.map(|u| u.clamp(-COMMAND_RANGE, COMMAND_RANGE)));
        let t = self.plant.time();
        self.plant
            .step(&commands)
            .map_err(|e| format!("the plant failed in the period from t = {t} s: {e}"))
    }

    fn boxed_clone(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), String> {
        visit_f64s(
            v,
            &|| "fmu.commands".into(),
            self.commands.as_flattened_mut(),
        );
        let p = &mut self.parameters;
        visit_f64(v, &|| "fmu.object.mass".into(), &mut p.mass);
        visit_f64s(v, &|| "fmu.object.com".into(), &mut p.com);
        visit_f64(v, &|| "fmu.supply_pressure".into(), &mut p.supply_pressure);
        self.built = self.parameters;
        self.plant.visit_bits(v).map_err(|e| e.to_string())
    }

    fn setup(&self) -> &Setup {
        &self.setup
    }
}
