//! Hydraulic VDC of one vertical cylinder lifting a mass: the actuator controller of docs/theory.md §2.2 in a
//! closed loop with the hydraulics crate's plant, from sensors only (stroke and pressures).
#![allow(missing_docs)]

use dualarm_hydraulics::CylinderParams;
use dualarm_hydraulics::loaded_cylinder::{LoadedCylinder, STANDARD_GRAVITY};
use dualarm_vdc_core::adaptation::Adaptation;
use dualarm_vdc_core::filters::Biquad;
use dualarm_vdc_core::hydraulic_control::{
    ActuatorAdaptation, ActuatorController, ActuatorEstimates, ActuatorGains, ActuatorGeometry,
    ActuatorInputs, CylinderParameters, ValveParameters,
};
use nalgebra::SVector;
use std::f64::consts::PI;

const DT: f64 = 1e-3;

struct Run {
    rms_error: f64,
    max_error: f64,
    saturated: f64,
    valve_estimate: ValveParameters,
}

fn run(valve_truth_scale: f64, seconds: f64) -> Run {
    let mut params = CylinderParams::default();
    for edge in ["c_p1", "c_n1", "c_p2", "c_n2"] {
        let c = params.get(edge).unwrap();
        params.set(edge, c * valve_truth_scale).unwrap();
    }
    let plant = LoadedCylinder {
        actuator: params.actuator(),
        mass: 500.0,
        gravity: STANDARD_GRAVITY,
    };
    let a = &plant.actuator;
    let nominal = CylinderParams::default().actuator();
    let geometry = ActuatorGeometry::of(a);
    let theta_f = SVector::<f64, 7>::from(nominal.friction.coefficients.to_array()).component_mul(
        &SVector::<f64, 7>::from([0.9, 1.1, 0.9, 1.1, 0.9, 1.1, 0.9]),
    );
    let v = &nominal.valve.flow;
    let est = ActuatorEstimates {
        friction: theta_f,
        cylinder: CylinderParameters::new(
            1.0 / (0.9 * nominal.chambers.fluid.bulk_modulus),
            geometry.area_a,
            geometry.area_b,
            10.0 * nominal.chambers.leakage,
        ),
        valve: ValveParameters::new(v.p1, v.n1, v.p2, v.n2) * 0.95,
    };
    let controller = ActuatorController {
        geometry,
        friction_shape: nominal.friction.shape,
        gains: ActuatorGains {
            rate: 5e-3,
            force: 2e-8,
        },
        adaptation: ActuatorAdaptation {
            friction: Adaptation {
                gain: SVector::repeat(1e5),
                lower: SVector::from([0.0, 0.0, -2000.0, 0.0, 0.0, 0.0, 0.0]),
                upper: SVector::from([6000.0, 6000.0, 1000.0, 6000.0, 6000.0, 1000.0, 1000.0]),
            },
            cylinder: Adaptation {
                gain: SVector::from([1e-20, 0.0, 0.0, 1e-30]),
                lower: SVector::from([
                    0.5 * est.cylinder[0],
                    geometry.area_a,
                    geometry.area_b,
                    0.01 * est.cylinder[3],
                ]),
                upper: SVector::from([
                    1.5 * est.cylinder[0],
                    geometry.area_a,
                    geometry.area_b,
                    100.0 * est.cylinder[3],
                ]),
            },
            valve: Adaptation::around(&est.valve, 0.5, 2.0, SVector::repeat(2e-14)),
        },
        force_rate_cutoff_hz: 8.0,
        friction_states: dualarm_vdc_core::hydraulic_control::FrictionStates::Measured,
    };
    let mut cs = controller.start(est, DT);
    let (mut rate_filter, mut pa_filter, mut pb_filter) = (
        Biquad::derivative(24.0, 1.0, DT),
        Biquad::low_pass(24.0, 1.0, DT),
        Biquad::low_pass(24.0, 1.0, DT),
    );
    let mut state = plant.rest(0.25, 0.0, 47.5e5);
    let (lambda, k, m) = (10.0, 2.0e4, 500.0);
    let n = (seconds / DT) as usize;
    let (mut sq, mut max, mut sat) = (0.0, 0.0_f64, 0usize);
    for step in 0..n {
        let t = step as f64 * DT;
        let w = 2.0 * PI / 4.0;
        let (xd, vd, ad) = (
            0.30 - 0.05 * (w * t).cos(),
            0.05 * w * (w * t).sin(),
            0.05 * w * w * (w * t).cos(),
        );
        let x = state.x;
        let xdot = rate_filter.step(x);
        let (pa, pb) = (
            pa_filter.step(state.actuator.pa),
            pb_filter.step(state.actuator.pb),
        );
        let xdot_r = vd + lambda * (xd - x);
        let xddot_r = ad + lambda * (vd - xdot);
        let f_cr = m * (xddot_r + STANDARD_GRAVITY) + k * (xdot_r - xdot);
        let out = controller.tick(
            &mut cs,
            &ActuatorInputs {
                x,
                xdot,
                pa,
                pb,
                xdot_required: xdot_r,
                force_required: f_cr,
                supply: geometry.supply_pressure,
            },
            DT,
        );
        if out.command_unsaturated.abs() >= 1.0 {
            sat += 1;
        }
        plant.advance(&mut state, out.command, 0.0, DT, 20);
        let e = xd - state.x;
        sq += e * e;
        max = max.max(e.abs());
    }
    Run {
        rms_error: (sq / n as f64).sqrt(),
        max_error: max,
        saturated: sat as f64 / n as f64,
        valve_estimate: cs.estimates.valve,
    }
}

#[test]
fn a_vertical_cylinder_tracks_a_sine_under_hydraulic_vdc() {
    let r = run(1.0, 8.0);
    println!(
        "tracking: rms {:.3e} m, max {:.3e} m, saturated {:.1} %",
        r.rms_error,
        r.max_error,
        100.0 * r.saturated
    );
    assert!(r.rms_error < 1e-3, "rms {} m", r.rms_error);
    assert!(r.saturated < 0.01);
}

/// The valve coefficients adapt towards the truth: with the plant's coefficients at 0.8 × nominal
/// and the estimates starting at 0.95 ×, they move at least halfway (below 0.875 ×) in 12 s.
#[test]
fn valve_coefficients_adapt_towards_the_truth() {
    let r = run(0.8, 12.0);
    let nominal = CylinderParams::default().get("c_p1").unwrap();
    let ratio = r.valve_estimate / nominal;
    println!(
        "valve estimates / nominal after 12 s: {:?}; tracking rms {:.3e} m",
        ratio.as_slice(),
        r.rms_error
    );
    // The extending edges P→A and B→T carry this motion's flow half the time each way.
    for k in 0..4 {
        assert!(ratio[k] < 0.875, "edge {k}: {}", ratio[k]);
        assert!(ratio[k] > 0.7, "edge {k} overshoots: {}", ratio[k]);
    }
}
