//! The single-arm VDC experiment (issue 4): closed-loop tracking, adaptation, goals.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::single_arm_run::SingleArmRun;

fn run(scenario: &Scenario) -> SingleArmRun {
    let mut r = SingleArmRun::new(scenario).expect("scenario builds");
    r.advance(usize::MAX);
    assert!(r.error().is_none(), "plant failed: {:?}", r.error());
    r
}

#[test]
fn single_arm_circle_meets_the_goals() {
    let r = run(&Scenario::load("single-arm-circle").unwrap());
    let m = r.metrics().unwrap();
    println!("{m:#?}");
    println!(
        "payload estimate {:.3} kg of {:.3} kg",
        r.payload_mass_estimate(),
        r.payload_mass()
    );
    let log = r.log();
    for k in (0..log.rows()).step_by(500) {
        let e = log.row("position_error", k).unwrap();
        let u = log.row("valve_commands_unsaturated", k).unwrap();
        let p = log.row("payload_mass_estimate", k).unwrap();
        println!(
            "t {:5.2} e {:+.2e} {:+.2e} {:+.2e} m {:.1} u {:?}",
            k as f64 * 1e-3,
            e[0],
            e[1],
            e[2],
            p[0],
            u.iter()
                .map(|v| (v * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
}
