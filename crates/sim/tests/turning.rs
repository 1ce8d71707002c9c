//! Paths that turn the object: waypoints with orientations, ω_d and ω̇_d fed forward in CMC
//! (eq. 15) and in PC's flange targets.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;

/// `paper`'s object turned +15° and then −15° about x while it moves up, across and back down.
const TURNING: &str = r#"extends = "paper"
[trajectory]
kind = "waypoints"
duration = 12.0
waypoints = [
    [1.0, 0.0, 1.5, 1.05, 0.0, 0.0, 0.0],
    [4.0, 0.0, 1.6, 1.15, 15.0, 0.0, 0.0],
    [7.0, 0.0, 1.4, 1.15, -15.0, 0.0, 0.0],
    [10.0, 0.0, 1.5, 1.05, 0.0, 0.0, 0.0],
]
"#;

fn run(kind: &str) -> dualarm_sim::metrics::Metrics {
    let scenario = Scenario::from_toml(TURNING, None).unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished(), "{kind}: {:?}", r.error());
    r.metrics().unwrap()
}

/// Measured: orientation error max 0.162 deg (PC) and 0.140 deg (CMC); without ω_d and ω̇_d fed
/// forward 0.527 and 16.9 deg. CMC's mass estimate: 378.6 kg at 12 s from its 322.2 kg start
/// (402.7 kg true): it moves towards the truth but is not within 1.5 % here, while the same
/// path without the turns ends at 397.7 kg (docs/results.md, "Paths that turn the object").
#[test]
fn both_controllers_track_a_path_that_turns_the_object() {
    for kind in ["pc", "cmc"] {
        let m = run(kind);
        println!(
            "{kind}: orientation max {:.4} deg, RMS {:.4} deg; position max {:.3} mm, RMS {:.3} mm; internal force max {:.1} N, moment max {:.1} N·m",
            m["orientation_error_max_deg"],
            m["orientation_error_rms_deg"],
            1e3 * m["position_error_max_m"],
            1e3 * m["position_error_rms_m"],
            m["internal_force_max_n"],
            m["internal_moment_max_nm"],
        );
        assert!(m["orientation_error_max_deg"] < 0.3, "{kind}");
        assert!(m["position_error_max_m"] < 3e-3, "{kind}");
        if kind == "cmc" {
            let mass = m["mass_estimate_final_kg"];
            println!("cmc: mass {mass:.2} kg");
            assert!((mass / 402.726 - 1.0).abs() < 0.07, "{mass}");
            assert!(m["internal_moment_max_nm"] < 0.6 * run("pc")["internal_moment_max_nm"]);
        }
    }
}
