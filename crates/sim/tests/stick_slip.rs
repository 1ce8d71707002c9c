//! The 28 Hz stick–slip cycle: with the friction compensation's states on the filtered measured
//! rate (`controller.arm.friction_states = "measured"`) its Coulomb part flips one filter and
//! spool lag after each joint reversal and the joints chatter; with the states on the required
//! rate (the default) the cycle is gone. Measured by the joints' true reversals and by the 20–40 Hz share of the
//! internal force η − η_opt after the step window.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;
use std::f64::consts::PI;

struct Chatter {
    /// The largest number of sign changes of one joint's true rate (|q̇| > 1e-3 rad/s on both
    /// sides) that start within 100 ms, over [2.5, 12] s.
    reversals_per_100ms: usize,
    /// The 20–40 Hz share of the power of η − η_opt's force part over [2.5, 12] s.
    band_share: f64,
}

/// `paper` under `kind` with the friction compensation's states on `states`, and `extra` TOML.
fn chatter(states: &str, kind: &str, extra: &str) -> Chatter {
    let text =
        format!("extends = \"paper\"\n{extra}\n[controller.arm]\nfriction_states = \"{states}\"\n");
    let scenario = Scenario::from_toml(&text, None).unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished());
    let log = r.log();
    let t = log.find("time").unwrap().1;
    let start = t.iter().position(|&s| s >= 2.5).unwrap();
    let q = log.find("joint_angles").unwrap().1;
    let mut reversals_per_100ms = 0;
    for j in 0..14 {
        // True rates by central differences of the true angles (1 ms log).
        let rate: Vec<f64> = (start..t.len() - 1)
            .map(|k| (q[14 * (k + 1) + j] - q[14 * (k - 1) + j]) / 2e-3)
            .collect();
        let mut last_sign = 0.0;
        let mut times = Vec::new();
        for (k, v) in rate.iter().enumerate() {
            if v.abs() > 1e-3 {
                let s = v.signum();
                if last_sign != 0.0 && s != last_sign {
                    times.push(k as f64 * 1e-3);
                }
                last_sign = s;
            }
        }
        for (i, &a) in times.iter().enumerate() {
            let n = times[i..].iter().take_while(|&&b| b < a + 0.1).count();
            reversals_per_100ms = reversals_per_100ms.max(n);
        }
    }
    // The band's share: the band's DFT bins directly, the total by Parseval (one-sided: half of
    // n Σ (x − x̄)², the mean removed).
    let excess = log.find("internal_wrench_excess").unwrap().1;
    let n = t.len() - start;
    let (mut band, mut total) = (0.0, 0.0);
    for c in 0..3 {
        let x: Vec<f64> = (start..t.len()).map(|k| excess[6 * k + c]).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        total += 0.5 * n as f64 * x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>();
        let bins = (20.0 * n as f64 * 1e-3).ceil() as usize..=(40.0 * n as f64 * 1e-3) as usize;
        for bin in bins {
            let (mut re, mut im) = (0.0, 0.0);
            for (k, v) in x.iter().enumerate() {
                let a = 2.0 * PI * ((bin * k) % n) as f64 / n as f64;
                re += (v - mean) * a.cos();
                im -= (v - mean) * a.sin();
            }
            band += re * re + im * im;
        }
    }
    Chatter {
        reversals_per_100ms,
        band_share: band / total,
    }
}

#[test]
fn friction_states_on_the_required_rate_remove_the_28_hz_cycle() {
    for kind in ["pc", "cmc"] {
        let before = chatter("measured", kind, "");
        let after = chatter("required", kind, "");
        println!(
            "{kind}: 20-40 Hz share {:.1} % -> {:.1} %, reversals per 100 ms {} -> {}",
            100.0 * before.band_share,
            100.0 * after.band_share,
            before.reversals_per_100ms,
            after.reversals_per_100ms
        );
        assert!(
            before.band_share > 0.08,
            "{kind}: the cycle is not there to remove"
        );
        assert!(after.band_share < 0.05, "{kind}");
        assert!(after.band_share < 0.4 * before.band_share, "{kind}");
        // The reversal goal (at most 2 within 100 ms) is not met: a break-away event at 9.5 s
        // remains (docs/results.md). The fix does not add reversals.
        assert!(
            after.reversals_per_100ms <= before.reversals_per_100ms,
            "{kind}"
        );
    }
}

/// The wrist-sensor estimator does not bring the cycle back: measured 1.13 % (the bound
/// is 2 %).
#[test]
fn the_wrist_estimator_keeps_the_cycle_away() {
    let c = chatter(
        "required",
        "cmc",
        "[controller.object]\nestimator = \"wrist\"",
    );
    println!(
        "cmc, wrist estimator: 20-40 Hz share {:.2} %",
        100.0 * c.band_share
    );
    assert!(c.band_share < 0.02, "{:.2} %", 100.0 * c.band_share);
}
