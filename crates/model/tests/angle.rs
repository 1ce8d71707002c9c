//! The joint angles' sine and cosine against the standard library's (glibc's, within an ulp of
//! the exact values) over the joints' range, near the multiples of π/2 where the reduction
//! cancels, far outside it, and on non-finite angles.
#![allow(missing_docs)]

mod common;
use common::Rng;
use dualarm_model::angle::sin_cos;
use std::f64::consts::FRAC_PI_2;

/// The distance of `a` from `b` in units in the last place of `b`.
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
    (a - b).abs() / ulp
}

/// Largest ulp distance from the standard library's over `angles`, and the share equal to it.
fn compare(angles: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut worst, mut equal, mut n) = (0.0f64, 0usize, 0usize);
    for x in angles {
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
        equal += usize::from(s == s0) + usize::from(c == c0);
        n += 2;
    }
    (worst, equal as f64 / n as f64)
}

#[test]
fn within_an_ulp_over_the_joints_range() {
    let mut rng = Rng(0x51_c05);
    let (worst, equal) = compare((0..400_000).map(|_| rng.uniform(-8.0, 8.0)));
    assert!(worst <= 1.0, "{worst} ulp");
    assert!(equal > 0.95, "{equal} of the values equal");
    let (worst, _) = compare((0..100_000).map(|_| rng.uniform(-1e-3, 1e-3)));
    assert!(worst <= 1.0, "small angles: {worst} ulp");
}

#[test]
fn within_an_ulp_where_the_reduction_cancels_and_far_out() {
    // The remainder is smallest at the doubles next to a multiple of π/2: those next to every
    // multiple up to the reduced range's 400 rad, each side (next to zero: the small angles above).
    let near = (-255i32..=255).filter(|&k| k != 0).flat_map(|k| {
        let m = f64::from(k) * FRAC_PI_2;
        (1..=8u64).flat_map(move |d| {
            let up = f64::from_bits(m.to_bits() + d);
            let down = f64::from_bits(m.to_bits() - d);
            [up, down, m + 1e-9, m - 1e-12]
        })
    });
    let (worst, _) = compare(near.filter(|x| x.abs() <= 400.0));
    assert!(worst <= 1.0, "near k π/2: {worst} ulp");
    // Beyond it, and on non-finite angles, the standard library's numbers.
    for x in [
        400.0000001,
        -1e3,
        1.6e6,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (s0.to_bits(), c0.to_bits()),
            "{x}"
        );
    }
    let (s, c) = sin_cos(f64::NAN);
    assert!(s.is_nan() && c.is_nan());
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
}
