//! The loop's watch (a drifting closure: tests/environment.rs): a machine pushed beyond its
//! hydraulics warns with the first place and time; the paper's run raises none of these; a
//! non-finite command stops the run naming its arm and joint.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;

#[test]
fn the_papers_run_raises_no_watch_warning() {
    let mut r = DualArmRun::new(
        &Setup::build(&Scenario::load("paper").unwrap()).unwrap(),
        Some("cmc"),
    )
    .unwrap();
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
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some("cmc")).unwrap();
    r.advance(usize::MAX);
    let w = r.warnings();
    println!("{w:#?}");
    // Measured: the rest state already needs 409 bar in the left elbow's rod side.
    let pressure = w
        .iter()
        .find(|w| w.contains("chamber pressure"))
        .unwrap_or_else(|| panic!("{w:?}"));
    assert!(
        pressure.contains("first p_b of arm 1 J4 at t = 0.000 s (408.95 bar)"),
        "{pressure}"
    );
}

#[test]
fn a_non_finite_command_names_its_arm_and_joint() {
    let scenario = Scenario::from_toml(
        "extends = \"paper\"\n[controller.arm]\nrate_gains = [1.0e-4, 1e308, 6.0e-5, 3.0e-3, 4.0e-5, 2.0e-3, 5.0e-5]\n",
        None,
    )
    .unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some("cmc")).unwrap();
    r.advance(usize::MAX);
    let e = r.error().expect("the run stops");
    assert_eq!(e.quantity, "valve_commands_unsaturated");
    assert!(
        e.arm.is_some() && e.joint.is_some() && !e.value.is_finite(),
        "{e:?}"
    );
    assert!(e.time < 0.1, "{}", e.time);
}

/// `log.every = 10` keeps a tenth of the rows and the last, and the metrics, accumulated over
/// every tick, are those of the full log exactly.
#[test]
fn a_decimated_log_gives_the_same_metrics() {
    let full = Scenario::load("paper").unwrap();
    let tenth = full
        .with_overrides(&[("log.every".into(), toml::Value::Integer(10))])
        .unwrap();
    for kind in ["pc", "cmc"] {
        let mut a = DualArmRun::new(&Setup::build(&full).unwrap(), Some(kind)).unwrap();
        let mut b = DualArmRun::new(&Setup::build(&tenth).unwrap(), Some(kind)).unwrap();
        a.advance(usize::MAX);
        b.advance(usize::MAX);
        assert!(a.finished() && b.finished());
        assert_eq!((a.log().rows(), b.log().rows()), (12_000, 1_201));
        let (ma, mb) = (a.metrics().unwrap(), b.metrics().unwrap());
        for (spec, value) in ma.iter().filter(|(s, _)| s.key != "wall_s") {
            assert_eq!(mb.get(spec.key), Some(value), "{kind}: {}", spec.key);
        }
        // The rows kept are the full log's rows 0, 10, ..., 11 990 and the last, 11 999.
        let (ta, tb) = (
            a.log()
                .find("mass_estimate")
                .or(a.log().find("time"))
                .unwrap()
                .1,
            b.log()
                .find("mass_estimate")
                .or(b.log().find("time"))
                .unwrap()
                .1,
        );
        assert_eq!(tb[1], ta[10]);
        assert_eq!(tb[1_200], ta[11_999]);
    }
}
