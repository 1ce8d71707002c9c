//! The projection update at and between its bounds, and the filters.
#![allow(missing_docs)]

use dualarm_vdc_core::adaptation::{Adaptation, projection};
use dualarm_vdc_core::filters::{Biquad, FirstOrder};
use nalgebra::SVector;

#[test]
fn projection_stops_only_at_a_bound_pushing_outwards() {
    assert_eq!(projection(2.0, 3.0, 0.0, 1.0, 0.5), 6.0);
    assert_eq!(projection(-2.0, 3.0, 0.0, 1.0, 0.5), -6.0);
    assert_eq!(
        projection(-2.0, 3.0, 0.0, 1.0, 0.0),
        0.0,
        "at the lower bound, pushing down"
    );
    assert_eq!(
        projection(2.0, 3.0, 0.0, 1.0, 0.0),
        6.0,
        "at the lower bound, pushing up"
    );
    assert_eq!(
        projection(2.0, 3.0, 0.0, 1.0, 1.0),
        0.0,
        "at the upper bound, pushing up"
    );
    assert_eq!(
        projection(-2.0, 3.0, 0.0, 1.0, 1.0),
        -6.0,
        "at the upper bound, pushing down"
    );
    // The property that removes the adaptation terms from the Lyapunov derivative.
    for (s, est, truth) in [
        (1.0, 1.0, 0.4),
        (-1.0, 0.0, 0.7),
        (0.3, 0.5, 0.2),
        (-0.3, 0.5, 0.9),
    ] {
        let p = projection(s, 2.0, 0.0, 1.0, est);
        assert!((truth - est) * (s - p / 2.0) <= 0.0);
    }
}

#[test]
fn limited_integrator_stays_inside_bounds_around_the_nominal() {
    let nominal = SVector::<f64, 3>::new(2.0, -1.0, 0.5);
    let a = Adaptation::around(&nominal, 0.5, 2.0, SVector::repeat(10.0));
    assert_eq!(a.lower, SVector::<f64, 3>::new(1.0, -2.0, 0.25));
    assert_eq!(a.upper, SVector::<f64, 3>::new(4.0, -0.5, 1.0));
    let mut est = nominal;
    let push = SVector::<f64, 3>::new(1.0, 1.0, -1.0);
    for _ in 0..1000 {
        a.update(&mut est, &push, 1e-2);
    }
    assert_eq!(est, SVector::<f64, 3>::new(4.0, -0.5, 0.25));
    assert_eq!(a.on_bounds(&est), 3);
    a.update(&mut est, &(-push), 1e-3);
    assert!((est - SVector::<f64, 3>::new(3.99, -0.51, 0.26)).norm() < 1e-12);
    assert_eq!(a.on_bounds(&est), 0);
}

#[test]
fn the_limited_integrator_is_the_projection_integrated_and_clipped() {
    // Estimates inside, on and beyond both bounds, signals of both signs and zero.
    let (lower, upper) = (-0.5, 2.0);
    let a = Adaptation::<1> {
        gain: SVector::repeat(3.0),
        lower: SVector::repeat(lower),
        upper: SVector::repeat(upper),
    };
    for est in [-1.0, -0.5, -0.4999, 0.0, 1.0, 1.9999, 2.0, 2.5] {
        for s in [-40.0, -1.0, -1e-9, 0.0, 1e-9, 1.0, 40.0] {
            let dt = 1e-2;
            let mut e = SVector::<f64, 1>::repeat(est);
            a.update(&mut e, &SVector::repeat(s), dt);
            let expect = (est + dt * projection(s, 3.0, lower, upper, est)).clamp(lower, upper);
            assert_eq!(e[0], expect, "estimate {est}, signal {s}");
        }
    }
}

#[test]
fn low_pass_starts_at_its_first_input_and_has_unit_dc_gain() {
    let mut f = Biquad::low_pass(24.0, 1.0, 1e-3);
    assert!((f.step(3.0) - 3.0).abs() < 1e-12);
    for _ in 0..10 {
        assert!((f.step(3.0) - 3.0).abs() < 1e-12);
    }
    let mut y = 0.0;
    for _ in 0..2000 {
        y = f.step(5.0);
    }
    assert!((y - 5.0).abs() < 1e-9);
    // A 100 Hz tone is attenuated by about (24/100)² at ζ = 1.
    let mut g = Biquad::low_pass(24.0, 1.0, 1e-4);
    let mut peak: f64 = 0.0;
    for k in 0..20000 {
        let out = g.step((2.0 * std::f64::consts::PI * 100.0 * k as f64 * 1e-4).sin());
        if k > 10000 {
            peak = peak.max(out.abs());
        }
    }
    let w = 100.0 / 24.0;
    let expect = 1.0 / (1.0 + w * w);
    assert!((peak - expect).abs() < 0.02 * expect, "{peak} vs {expect}");
}

#[test]
fn filtered_derivative_of_a_ramp_is_its_slope() {
    let mut d = Biquad::derivative(24.0, 1.0, 1e-3);
    assert_eq!(d.step(1.0), 0.0, "starts at rest");
    let mut y = 0.0;
    for k in 1..2000 {
        y = d.step(1.0 + 0.3 * k as f64 * 1e-3);
    }
    assert!((y - 0.3).abs() < 1e-9, "{y}");
}

#[test]
fn first_order_filter_is_exact_for_held_inputs() {
    let mut f = FirstOrder::new(30.0, 1e-3);
    assert_eq!(f.step(2.0), 2.0);
    let y = f.step(3.0);
    assert!((y - (3.0 - (-30.0f64 * 1e-3).exp())).abs() < 1e-15);
}

#[test]
fn a_bank_filters_each_channel_as_its_own_biquad_does() {
    for single in [
        Biquad::derivative(8.0, 1.0, 1e-3),
        Biquad::low_pass(24.0, 0.7, 1e-3),
    ] {
        let mut bank = single.bank::<3>();
        let mut each = [single; 3];
        for t in 0..500 {
            let x =
                SVector::<f64, 3>::from_fn(|k, _| ((t * (k + 2)) as f64 * 0.01).sin() + k as f64);
            let y = bank.step(&x);
            for k in 0..3 {
                assert_eq!(
                    y[k].to_bits(),
                    each[k].step(x[k]).to_bits(),
                    "tick {t}, channel {k}"
                );
            }
        }
    }
}
