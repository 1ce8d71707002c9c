//! The clearance between the arms, the object and the supports: parry's capsule distances
//! against an independent brute-force distance between the links' segments, and along runs.
#![allow(missing_docs)]

use dualarm_model::{JointVector, Pose};
use dualarm_sim::Scenario;
use dualarm_sim::clearance::shapes;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::MetricValue;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::rest_state;
use nalgebra::Vector3;

/// Each link's segment in the world, from the model's kinematics (not the clearance code's).
fn segments(s: &Scenario, q: &[JointVector; 2]) -> [[(Vector3<f64>, Vector3<f64>); 7]; 2] {
    let m = Setup::build(s).unwrap().plant().clone();
    std::array::from_fn(|i| {
        let arm = &m.arms[i].model;
        let poses = arm.body_poses(&q[i]);
        std::array::from_fn(|j| {
            let end = if j < 6 {
                arm.links[j + 1].placement.translation
            } else {
                arm.flange.translation
            };
            (poses[j].translation, poses[j].transform_point(&end))
        })
    })
}

/// The distance between two segments by sampling both densely (an upper bound within the
/// sampling's half-step of the truth).
fn sampled(a: (Vector3<f64>, Vector3<f64>), b: (Vector3<f64>, Vector3<f64>)) -> f64 {
    let n = 400;
    let mut best = f64::INFINITY;
    for i in 0..=n {
        let p = a.0 + (a.1 - a.0) * (i as f64 / n as f64);
        for k in 0..=n {
            let r = b.0 + (b.1 - b.0) * (k as f64 / n as f64);
            best = best.min((p - r).norm());
        }
    }
    best
}

#[test]
fn the_arms_closest_links_match_a_brute_force_distance() {
    let s = Scenario::from_toml(
        "extends = \"paper\"\n[arm]\nlink_radii = [0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11]\n",
        None,
    )
    .unwrap();
    let setup = Setup::build(&s).unwrap();
    let start = rest_state(setup.plant(), &setup).unwrap();
    let object = Pose::new(
        start.object.orientation.to_rotation_matrix(),
        start.object.position,
    );
    let radii = [0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11];
    let shapes = shapes(&setup);
    // The start posture and the arms turned towards each other at the shoulder, closer and closer.
    for turn in [0.0, 0.2, 0.4, 0.6] {
        let mut q = [start.arms[0].q, start.arms[1].q];
        q[0][0] += turn;
        q[1][0] -= turn;
        let c = shapes.at(&q, &object);
        let seg = segments(&s, &q);
        let mut brute = (f64::INFINITY, 0, 0);
        for j in 0..7 {
            for k in 0..7 {
                if j == 6 && k == 6 {
                    continue; // both welded to the box's ends: left out
                }
                let d = sampled(seg[0][j], seg[1][k]) - radii[j] - radii[k];
                if d < brute.0 {
                    brute = (d, j, k);
                }
            }
        }
        let half_step = 0.5 * 1.2 / 400.0;
        assert!(
            (c.arms.distance - brute.0).abs() < half_step,
            "turn {turn}: parry {:?}, brute force {brute:?}",
            c.arms
        );
    }
}

fn metric(r: &DualArmRun, key: &str) -> Option<f64> {
    match r.metrics().unwrap().get(key) {
        Some(MetricValue::Number(x)) => Some(x),
        _ => None,
    }
}

#[test]
fn runs_report_their_clearances_and_flag_arms_that_overlap() {
    let run = |extra: &str| {
        let s = Scenario::from_toml(&format!("extends = \"paper\"\n{extra}"), None).unwrap();
        let mut r = DualArmRun::new(&Setup::build(&s).unwrap(), Some("cmc")).unwrap();
        r.advance(2000);
        r
    };
    let r = run("");
    let arms = metric(&r, "arm_clearance_min_m").unwrap();
    assert!(arms > 0.0 && arms < 2.0, "{arms}");
    assert!(metric(&r, "arm_object_clearance_min_m").unwrap() > 0.0);
    assert_eq!(metric(&r, "arm_support_clearance_min_m"), None);
    assert!(!r.warnings().iter().any(|w| w.contains("overlap")));
    // Links so thick that the arms' shapes meet: flagged, naming the links, and negative.
    let fat = run(&format!(
        "[arm]\nlink_radii = [{}]\n",
        ["0.6"; 7].join(", ")
    ));
    let arms = metric(&fat, "arm_clearance_min_m").unwrap();
    assert!(arms < 0.0, "{arms}");
    let w = fat.warnings();
    assert!(
        w.iter()
            .any(|w| w.contains("the arms' shapes overlap: link")),
        "{w:?}"
    );
}
