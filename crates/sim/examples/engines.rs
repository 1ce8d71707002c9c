//! `paper` under one controller on both engines, on the machine both simulate (the cylinders
//! lumped): every metric side by side and how far apart {O} runs.
//!
//! ```text
//! cargo run --release -p dualarm-sim --example engines -- cmc ['[plant.rapier]' 'step = 0.000125']
//! ```
//! Extra arguments are TOML lines appended to the scenario (a finer rapier step, more solver
//! iterations), for the convergence study of docs/engines.md.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::MetricValue;
use dualarm_sim::setup::Setup;

fn run(kind: &str, engine: &str, extra: &str) -> DualArmRun {
    let text = format!(
        "extends = \"paper\"\n[plant]\nengine = \"{engine}\"\nlumped_cylinders = true\n{extra}\n"
    );
    let scenario = Scenario::from_toml(&text, None).expect("a valid scenario");
    let start = std::time::Instant::now();
    let mut r = DualArmRun::new(
        &Setup::build(&scenario).expect("the scenario builds"),
        Some(kind),
    )
    .expect("a dual-arm controller");
    r.advance(usize::MAX);
    println!(
        "{engine}: {:.2} s wall, stopped by {:?}",
        start.elapsed().as_secs_f64(),
        r.error()
    );
    r
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.first().map_or("cmc", String::as_str);
    let extra = args.get(1..).unwrap_or_default().join("\n");
    let (a, b) = (run(kind, "exact", ""), run(kind, "rapier", &extra));
    let (ma, mb) = (a.metrics().expect("metrics"), b.metrics().expect("metrics"));
    println!(
        "{:40} {:>14} {:>14} {:>9}",
        "metric", "exact", "rapier", "change"
    );
    for (spec, v) in ma.iter() {
        if let (MetricValue::Number(x), Some(MetricValue::Number(y))) = (v, mb.get(spec.key)) {
            let change = 100.0 * (y - x) / x.abs().max(f64::MIN_POSITIVE);
            println!("{:40} {x:>14.6e} {y:>14.6e} {change:>8.3}%", spec.key);
        }
    }
    let position = |r: &DualArmRun| r.log().find("object_position").expect("logged").1.to_vec();
    let (pa, pb) = (position(&a), position(&b));
    let d: Vec<f64> = pa
        .chunks(3)
        .zip(pb.chunks(3))
        .map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).powi(2)).sum::<f64>().sqrt())
        .collect();
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    let max = d.iter().fold(0.0_f64, |m, x| m.max(*x));
    println!(
        "{{O}} apart: {rms:.4e} m RMS, {max:.4e} m at most, over {} ticks",
        d.len()
    );
    for (name, r) in [("exact", &a), ("rapier", &b)] {
        println!("{name}: largest closure drift {:.3e} m", closure_drift(r));
    }
}

/// The largest distance of a flange from its grasp frame over the logged ticks (m).
fn closure_drift(r: &DualArmRun) -> f64 {
    let s = Scenario::load("paper").expect("built in");
    let model = Setup::build(&s).expect("paper builds").plant().clone();
    let log = r.log();
    let column = |name| log.find(name).expect("logged").1;
    let (q, p, o) = (
        column("joint_angles"),
        column("object_position"),
        column("object_quaternion"),
    );
    let mut worst = 0.0_f64;
    for k in 0..p.len() / 3 {
        let w = [o[4 * k], o[4 * k + 1], o[4 * k + 2], o[4 * k + 3]];
        let object = dualarm_model::Pose::new(
            dualarm_model::spatial::rotation_from_wxyz(w),
            nalgebra::Vector3::new(p[3 * k], p[3 * k + 1], p[3 * k + 2]),
        );
        for i in 0..2 {
            let at = 14 * k + 7 * i;
            let qi = dualarm_model::JointVector::from_column_slice(&q[at..at + 7]);
            let flange = model.arms[i].model.flange_pose(&qi);
            let target = object.compose(model.object.grasp(i));
            worst = worst.max((flange.translation - target.translation).norm());
        }
    }
    worst
}
