//! The loop's watch (a drifting closure: tests/environment.rs): a machine pushed beyond its
//! hydraulics warns with the first place and time; the paper's run raises none of these; a
//! non-finite command stops the run naming its arm and joint.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;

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
