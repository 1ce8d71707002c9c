//! The spool's exact motion over a step against its rate equations integrated finely, in each of
//! the slew limiter's regimes and across the switch between them.
#![allow(missing_docs)]

use dualarm_hydraulics::valve::{SpoolState, Valve};
use dualarm_hydraulics::{CylinderParams, SpoolMotion};

const H: f64 = 1e-3;

fn valve() -> Valve {
    CylinderParams::default().actuator().valve
}

/// `n` classical RK4 steps of [`Valve::spool_rates`] over `t`. The limiter's kink, where a step
/// straddles it, costs RK4 its order: at n = 20 000 (steps of 50 ns) a switching case is still
/// 1.0e-11 off the exact path, at 80 000 below 1e-11.
fn fine(valve: &Valve, s: &SpoolState, command: f64, t: f64, n: usize) -> SpoolState {
    let add = |s: &SpoolState, k: &SpoolState, c: f64| SpoolState {
        position: s.position + c * k.position,
        velocity: s.velocity + c * k.velocity,
        reference: s.reference + c * k.reference,
    };
    let h = t / n as f64;
    let mut y = *s;
    for _ in 0..n {
        let k1 = valve.spool_rates(&y, command);
        let k2 = valve.spool_rates(&add(&y, &k1, 0.5 * h), command);
        let k3 = valve.spool_rates(&add(&y, &k2, 0.5 * h), command);
        let k4 = valve.spool_rates(&add(&y, &k3, h), command);
        let k = SpoolState {
            position: k1.position + 2.0 * k2.position + 2.0 * k3.position + k4.position,
            velocity: k1.velocity + 2.0 * k2.velocity + 2.0 * k3.velocity + k4.velocity,
            reference: k1.reference + 2.0 * k2.reference + 2.0 * k3.reference + k4.reference,
        };
        y = add(&y, &k, h / 6.0);
    }
    y
}

/// The largest difference, the velocity scaled by 1/ω_n so that all three are fractions of the
/// full opening.
fn distance(valve: &Valve, a: &SpoolState, b: &SpoolState) -> f64 {
    [
        a.position - b.position,
        (a.velocity - b.velocity) / valve.natural_frequency,
        a.reference - b.reference,
    ]
    .iter()
    .fold(0.0, |m, d| m.max(d.abs()))
}

/// Start states and commands for every case: following (gap within R τ_r = 0.05), clamped over
/// the whole step (gap above 0.15), and reaching the band in either half (gaps 0.06 and 0.12),
/// both signs, a saturated command, and random ones.
fn cases() -> Vec<(SpoolState, f64)> {
    let at = |position: f64, velocity: f64, reference: f64| SpoolState {
        position,
        velocity,
        reference,
    };
    let mut cases = vec![
        (at(0.1, 0.5, 0.1), 0.13),
        (at(0.1, -2.0, 0.1), 0.5),
        (at(0.0, 0.0, 0.0), 0.06),
        (at(0.0, 0.0, 0.0), -0.12),
        (at(0.3, 1.0, 0.2), -0.9),
        (at(-0.2, 0.0, -0.25), 1.7),
    ];
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..40 {
        let r = 0.8 * uniform();
        let s = at(r + 0.1 * uniform(), 3.0 * uniform(), r);
        cases.push((s, r + 0.2 * uniform()));
    }
    cases
}

#[test]
fn the_exact_path_matches_the_rates_integrated_finely() {
    let valve = valve();
    let motion = SpoolMotion::new(&valve, H);
    for (s, u) in cases() {
        let path = motion.path(&s, u);
        for (t, got) in [(0.5 * H, path.middle), (H, path.end)] {
            let want = fine(&valve, &s, u, t, 80_000);
            let d = distance(&valve, &got, &want);
            assert!(
                d < 1e-11,
                "{s:?} under {u} at {t}: {d:.2e}\n{got:?}\n{want:?}"
            );
        }
    }
}

#[test]
fn two_half_steps_make_the_whole_step() {
    // Each regime's exponentials and the switch's on-the-fly ones composed differently.
    let valve = valve();
    let (whole, half) = (
        SpoolMotion::new(&valve, H),
        SpoolMotion::new(&valve, 0.5 * H),
    );
    for (s, u) in cases() {
        let first = half.path(&s, u).end;
        let twice = half.path(&first, u).end;
        let d = distance(&valve, &whole.path(&s, u).end, &twice);
        assert!(d < 1e-13, "{s:?} under {u}: {d:.2e}");
    }
}

#[test]
fn rk4_misses_the_limiters_final_approach_that_the_exact_path_keeps() {
    // τ_r = 0.5 ms: over 1 ms the gap decays by e⁻² = 0.135; RK4's stability function gives 1/3.
    let valve = valve();
    let s = SpoolState::default();
    let u = 0.01;
    let end = SpoolMotion::new(&valve, H).path(&s, u).end;
    let gap = (u - end.reference) / u;
    assert!((gap - (-2.0f64).exp()).abs() < 1e-12, "{gap}");
    let rk4 = fine(&valve, &s, u, H, 1);
    assert!(((u - rk4.reference) / u - 1.0 / 3.0).abs() < 1e-12);
}

#[test]
fn a_changed_valve_is_refitted() {
    let valve = valve();
    let mut motion = SpoolMotion::default();
    motion.refit(&valve, H);
    assert_eq!(motion, SpoolMotion::new(&valve, H));
    let slower = Valve {
        natural_frequency: 0.5 * valve.natural_frequency,
        ..valve
    };
    motion.refit(&slower, H);
    let (s, u) = (SpoolState::default(), 0.02);
    assert_eq!(motion.path(&s, u), SpoolMotion::new(&slower, H).path(&s, u));
    assert_ne!(motion.path(&s, u), SpoolMotion::new(&valve, H).path(&s, u));
}

#[test]
fn a_non_finite_command_or_state_gives_non_finite_states_without_a_panic() {
    let motion = SpoolMotion::new(&valve(), H);
    let finite = SpoolState::default();
    let nan = SpoolState {
        reference: f64::NAN,
        ..finite
    };
    let infinite = SpoolState {
        reference: f64::INFINITY,
        ..finite
    };
    for (s, u) in [(finite, f64::NAN), (nan, 0.3), (infinite, 0.3)] {
        let path = motion.path(&s, u);
        for p in [path.middle, path.end] {
            assert!(
                !(p.position.is_finite() && p.reference.is_finite()),
                "{s:?} {u}: {p:?}"
            );
        }
    }
    // An infinite command saturates like any other.
    assert_eq!(
        motion.path(&finite, f64::INFINITY),
        motion.path(&finite, 1.0)
    );
}
