//! The dual-arm run reaches its plant only through the `Environment` trait: over a wrapper that
//! forwards every call (as a second engine would implement them) it logs the same run, bit for bit;
//! and when that engine's truth shows the closure failing, the loop's watch stops the run.
#![allow(missing_docs)]

use dualarm_model::Measurements;
use dualarm_model::ValveCommands;
use dualarm_plant::environment::{Environment, Parameter, RigidPlant, Truth};
use dualarm_plant::error::PlantError;
use dualarm_plant::state::PlantState;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::health::CLOSURE_TOLERANCE;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::rigid_plant;

/// Forwards to the rigid plant and counts the periods stepped; from `drift.0` s on, its truth
/// moves the object off the grasps at `drift.1` m/s, as an engine losing its closure would.
#[derive(Clone)]
struct Forwarding {
    inner: RigidPlant,
    steps: usize,
    drift: (f64, f64),
}

impl Environment for Forwarding {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn measurements(&self) -> Measurements {
        self.inner.measurements()
    }
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        self.steps += 1;
        self.inner.step(commands)
    }
    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }
    fn truth(&self) -> Truth {
        let mut t = self.inner.truth();
        let (from, rate) = self.drift;
        t.object.position.x += rate * (self.time() - from).max(0.0);
        t
    }
    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
        self.inner.set_state(state, time)
    }
    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        self.inner.set_parameter(parameter)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
    fn boxed_clone(&self) -> Box<dyn Environment> {
        Box::new(self.clone())
    }
    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError> {
        self.inner.replace_state(state)
    }
}

#[test]
fn a_run_over_another_environment_logs_the_same_run() {
    let scenario = Scenario::load("paper").unwrap();
    for kind in dualarm_sim::controllers::REGISTRY
        .iter()
        .filter(|e| e.is_dual_arm())
        .map(|e| e.name)
    {
        let mut ours = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
        let plant = Forwarding {
            inner: rigid_plant(&Setup::build(&scenario).unwrap()).unwrap(),
            steps: 0,
            drift: (0.0, 0.0),
        };
        let mut theirs =
            DualArmRun::with_environment(&Setup::build(&scenario).unwrap(), Some(kind), plant)
                .unwrap();
        // Through the velocity step at 2 s.
        assert_eq!(ours.advance(2300), 2300);
        assert_eq!(theirs.advance(2300), 2300);
        assert_eq!(theirs.plant().steps, 2300);
        for ((a, da), (b, db)) in ours.log().channels().zip(theirs.log().channels()) {
            assert_eq!(a.name, b.name);
            let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(da), bits(db), "{kind:?}: {}", a.name);
        }
        assert_eq!(
            ours.log().channels().count(),
            theirs.log().channels().count()
        );
    }
}

/// Every joint's valve fully open for `ms` periods; the joint angles' largest change (rad).
fn travel(plant: &mut dyn Environment, ms: usize) -> f64 {
    let q0 = plant.truth().arms.map(|a| a.q);
    for _ in 0..ms {
        plant.step(&[[1.0; 7]; 2]).unwrap();
    }
    let q1 = plant.truth().arms.map(|a| a.q);
    (0..2).map(|i| (q1[i] - q0[i]).amax()).fold(0.0, f64::max)
}

#[test]
fn a_valve_without_flow_gain_moves_nothing() {
    let scenario = Scenario::load("paper").unwrap();
    let mut open = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    let mut shut = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    for arm in 0..2 {
        for joint in 0..7 {
            shut.set_parameter(Parameter::ValveFlowGain {
                arm,
                joint,
                factor: 0.0,
            })
            .unwrap();
        }
    }
    let (a, b) = (travel(&mut open, 50), travel(&mut shut, 50));
    println!("50 ms with every valve open: {a:.3e} rad, with no flow gain {b:.3e} rad");
    assert!(a > 1e-3 && b < 1e-2 * a, "{a} {b}");
}

#[test]
fn a_heavier_object_sinks_further_on_the_oil_columns() {
    let scenario = Scenario::load("paper").unwrap();
    let mut plant = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    let mut heavy = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    let body = plant.model().object.body;
    heavy
        .set_parameter(Parameter::Object(body.scaled(2.0)))
        .unwrap();
    assert_eq!(heavy.model().object.body.mass, 2.0 * body.mass);
    for _ in 0..200 {
        plant.step(&[[0.0; 7]; 2]).unwrap();
        heavy.step(&[[0.0; 7]; 2]).unwrap();
    }
    let z = |p: &RigidPlant| p.truth().object.position.z;
    println!(
        "z after 0.2 s, valves closed: {:.6} m, twice the mass {:.6} m",
        z(&plant),
        z(&heavy)
    );
    assert!(z(&heavy) < z(&plant) - 1e-5);
}

/// The plant keeps its object's constant terms between periods: a new object renews them, so a
/// plant told of it runs as one built with it, bit for bit.
#[test]
fn a_plant_given_a_new_object_runs_as_one_built_with_it() {
    let scenario = Scenario::load("paper").unwrap();
    let mut told = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    let mut body = told.model().object.body.scaled(1.5);
    body.com = nalgebra::Vector3::new(0.02, -0.01, 0.03);
    let mut model = told.model().clone();
    model.object.body = body;
    let start = told.truth().state();
    let mut built = RigidPlant::new(model, &start).unwrap();
    told.set_parameter(Parameter::Object(body)).unwrap();
    let commands = [[0.05, -0.02, 0.03, 0.0, 0.01, -0.04, 0.02]; 2];
    for _ in 0..100 {
        told.step(&commands).unwrap();
        built.step(&commands).unwrap();
    }
    assert_eq!(told.truth(), built.truth());
}

#[test]
fn parameters_and_states_are_checked_naming_the_field() {
    let scenario = Scenario::load("paper").unwrap();
    let mut plant = rigid_plant(&Setup::build(&scenario).unwrap()).unwrap();
    let field = |e: PlantError| match e {
        PlantError::InvalidInput { field, .. } => field,
        other => panic!("{other:?}"),
    };
    for (p, name) in [
        (Parameter::SupplyPressure(f64::NAN), "supply_pressure"),
        (Parameter::SupplyPressure(1.0), "supply_pressure"),
        (
            Parameter::ValveFlowGain {
                arm: 2,
                joint: 0,
                factor: 1.0,
            },
            "valve_flow_gain",
        ),
        (
            Parameter::ValveFlowGain {
                arm: 0,
                joint: 0,
                factor: -1.0,
            },
            "valve_flow_gain",
        ),
        (
            Parameter::Object(plant.model().object.body.scaled(-1.0)),
            "object",
        ),
    ] {
        assert_eq!(field(plant.set_parameter(p).unwrap_err()), name, "{p:?}");
    }
    plant
        .set_parameter(Parameter::SupplyPressure(150e5))
        .unwrap();
    assert!(
        plant.model().arms[1].actuators[6]
            .model
            .supply
            .supply_pressure
            == 150e5,
        "every valve of both arms"
    );
    let mut s = plant.truth().state();
    s.arms[1].qd[3] = f64::NAN;
    assert_eq!(field(plant.set_state(&s, 0.0).unwrap_err()), "qd");
    let s = plant.truth().state();
    assert_eq!(
        field(plant.set_state(&s, f64::INFINITY).unwrap_err()),
        "time"
    );
    plant.set_state(&s, 1.0).unwrap();
    assert_eq!(plant.time(), 1.0);
}

#[test]
fn a_drifting_closure_stops_the_run_naming_arm_time_and_drift() {
    let scenario = Scenario::load("paper").unwrap();
    let plant = Forwarding {
        inner: rigid_plant(&Setup::build(&scenario).unwrap()).unwrap(),
        steps: 0,
        drift: (0.5, 1e-3),
    };
    let mut r = DualArmRun::with_environment(&Setup::build(&scenario).unwrap(), Some("cmc"), plant)
        .unwrap();
    r.advance(usize::MAX);
    let e = r.error().expect("the watch stops the run").clone();
    assert_eq!((e.quantity, e.arm), ("closure", Some(0)));
    // 1e-5 m at 1 mm/s: 10 ms after the drift starts, seen at the next check (every 10 ticks).
    assert!((0.510..=0.521).contains(&e.time), "{}", e.time);
    assert!(
        e.value > CLOSURE_TOLERANCE && e.value < 2.2e-5,
        "{}",
        e.value
    );
    assert!(
        e.reason.contains("arm 1") && e.reason.contains("{T1}"),
        "{}",
        e.reason
    );
    assert!(!r.finished() && r.log().rows() > 500);
}
