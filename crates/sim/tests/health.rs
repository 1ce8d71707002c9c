//! The loop's watch: a closure that drifts stops the run naming the arm, the time and the drift;
//! a machine pushed beyond its hydraulics warns with the first place and time; the paper's run
//! raises none of these; a non-finite command names its arm and joint.
#![allow(missing_docs)]

use dualarm_model::{Measurements, ValveCommands};
use dualarm_plant::dynamics::PlantError;
use dualarm_plant::environment::{Environment, Parameter, Truth};
use dualarm_plant::state::PlantState;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::health::CLOSURE_TOLERANCE;
use dualarm_sim::setup::plant::environment;

/// An engine whose reported object slides off the grasps from `from` s at `rate` m/s, as an
/// engine that loses its closure would report it.
struct Drifting {
    inner: Box<dyn Environment>,
    from: f64,
    rate: f64,
}

impl Environment for Drifting {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }
    fn measurements(&self) -> Measurements {
        self.inner.measurements()
    }
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        self.inner.step(commands)
    }
    fn truth(&self) -> Truth {
        let mut t = self.inner.truth();
        t.object.position.x += self.rate * (self.time() - self.from).max(0.0);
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
}

#[test]
fn a_drifting_closure_stops_the_run_naming_arm_time_and_drift() {
    let scenario = Scenario::load("paper").unwrap();
    let plant = Drifting {
        inner: environment(&scenario).unwrap(),
        from: 0.5,
        rate: 1e-3,
    };
    let mut r = DualArmRun::with_environment(&scenario, Some("cmc"), plant).unwrap();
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

#[test]
fn the_papers_run_raises_no_watch_warning() {
    let mut r = DualArmRun::new(&Scenario::load("paper").unwrap(), Some("cmc")).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished());
    let w = r.warnings();
    assert!(
        !w.iter()
            .any(|w| w.contains("chamber pressure") || w.contains("end stop")),
        "{w:?}"
    );
}

#[test]
fn an_object_ten_times_too_heavy_warns_where_and_when() {
    let scenario = Scenario::from_toml(
        "extends = \"paper\"\n[object]\nmass = 4000.0\n[trajectory]\nduration = 2.0\n",
        None,
    )
    .unwrap();
    let mut r = DualArmRun::new(&scenario, Some("cmc")).unwrap();
    r.advance(usize::MAX);
    let w = r.warnings();
    println!("{w:#?}");
    let pressure = w.iter().find(|w| w.contains("chamber pressure"));
    let stop = w.iter().find(|w| w.contains("end stop"));
    assert!(pressure.is_some() || stop.is_some(), "{w:?}");
    for w in pressure.iter().chain(stop.iter()) {
        assert!(w.contains(" of arm ") || w.contains("first arm "), "{w}");
        assert!(w.contains(" J") && w.contains("t = "), "{w}");
    }
}

#[test]
fn a_non_finite_command_names_its_arm_and_joint() {
    let scenario = Scenario::from_toml(
        "extends = \"paper\"\n[controller.arm]\nrate_gains = [1.0e-4, 1e308, 6.0e-5, 3.0e-3, 4.0e-5, 2.0e-3, 5.0e-5]\n",
        None,
    )
    .unwrap();
    let mut r = DualArmRun::new(&scenario, Some("cmc")).unwrap();
    r.advance(usize::MAX);
    let e = r.error().expect("the run stops");
    assert_eq!(e.quantity, "valve_commands_unsaturated");
    assert!(
        e.arm.is_some() && e.joint.is_some() && !e.value.is_finite(),
        "{e:?}"
    );
    assert!(e.time < 0.1, "{}", e.time);
}
