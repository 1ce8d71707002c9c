//! A fingerprint of every logged channel of the paper runs (PC, PC-adaptive, CMC) and of the
//! single arm: a change meant to leave results bit-identical (a faster kernel, another build)
//! must leave these lines unchanged.
//!
//! ```text
//! cargo run --release -p dualarm-sim --example fingerprint [-- '[plant]' 'integrator_step = 5e-4']
//! ```
//! Extra arguments are TOML lines appended to both scenarios (to fingerprint an earlier default).
//! The hash (std's `DefaultHasher`) is stable within one toolchain: compare builds of one Rust.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;
use dualarm_sim::single_arm_run::SingleArmRun;
use std::hash::{DefaultHasher, Hasher};

fn fingerprint<'a>(channels: impl Iterator<Item = (&'a str, &'a [f64])>) -> u64 {
    let mut h = DefaultHasher::new();
    for (name, values) in channels {
        h.write(name.as_bytes());
        for v in values {
            h.write_u64(v.to_bits());
        }
    }
    h.finish()
}

fn main() {
    let extra = std::env::args().skip(1).collect::<Vec<_>>().join("\n");
    let load = |name: &str| {
        Scenario::from_toml(&format!("extends = \"{name}\"\n{extra}\n"), None).expect("valid")
    };
    let paper = load("paper");
    for kind in ["pc", "pc-adaptive", "cmc"] {
        let start = std::time::Instant::now();
        let mut r = DualArmRun::new(
            &Setup::build(&paper).expect("the scenario builds"),
            Some(kind),
        )
        .expect("a dual-arm controller");
        r.advance(usize::MAX);
        let f = fingerprint(r.log().channels().map(|(s, v)| (s.name, v)));
        println!(
            "paper {kind:12} {f:016x}  ({:.2} s)",
            start.elapsed().as_secs_f64()
        );
    }
    let single = load("single-arm-circle");
    let mut r = SingleArmRun::new(&Setup::build(&single).expect("the scenario builds"))
        .expect("a single-arm controller");
    r.advance(usize::MAX);
    let f = fingerprint(r.log().channels().map(|(s, v)| (s.name, v)));
    println!("single-arm-circle  {f:016x}");
}
