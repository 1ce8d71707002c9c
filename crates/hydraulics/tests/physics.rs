//! Physics of one valve-controlled cylinder: stiffness, steady flow, volume balance, limits.
#![allow(missing_docs)]

use dualarm_hydraulics::CylinderParams;
use dualarm_hydraulics::loaded_cylinder::{LoadedCylinder, STANDARD_GRAVITY, Start, Trace};

const DT: f64 = 1e-3;

fn system(params: &CylinderParams, mass: f64, gravity: bool) -> LoadedCylinder {
    params.validate().expect("valid parameters");
    LoadedCylinder {
        actuator: params.actuator(),
        mass,
        gravity: if gravity { STANDARD_GRAVITY } else { 0.0 },
    }
}

fn run(
    sys: &LoadedCylinder,
    start: &Start,
    commands: &[f64],
    loads: &[f64],
    dt: f64,
    substeps: usize,
) -> Trace {
    sys.simulate(start, commands, loads, dt, substeps)
        .expect("simulation runs")
}

fn low_side(p: &CylinderParams) -> f64 {
    0.25 * p.circuit.supply_pressure
}

fn all_finite(t: &Trace) -> bool {
    [&t.x, &t.v, &t.pa, &t.pb, &t.spool, &t.friction]
        .iter()
        .all(|s| s.iter().all(|v| v.is_finite()))
}

/// A 1 kN load step on a locked cylinder compresses the oil columns by ΔF/k_h, then holds.
#[test]
fn locked_cylinder_deflects_by_the_oil_column_stiffness_and_holds() {
    let p = CylinderParams::default();
    let sys = system(&p, 300.0, true);
    let x0 = 0.5 * p.geometry.stroke;
    let start = sys.rest(x0, 0.0, low_side(&p));
    let k_h = sys
        .actuator
        .chambers
        .hydraulic_stiffness(start.actuator.pa, start.actuator.pb, x0);
    let n = 5000;
    let loads: Vec<f64> = (0..n).map(|k| if k < 100 { 0.0 } else { 1000.0 }).collect();
    let t = run(&sys, &start, &vec![0.0; n], &loads, DT, 20);
    assert!(all_finite(&t));
    let settled = t.x[4000] - x0;
    let predicted = -1000.0 / k_h;
    assert!(
        ((settled - predicted) / predicted).abs() < 0.01,
        "deflection {settled:e} m, predicted {predicted:e} m"
    );
    let window = &t.x[4000..=5000];
    let spread = window.iter().cloned().fold(f64::MIN, f64::max)
        - window.iter().cloned().fold(f64::MAX, f64::min);
    println!(
        "load step: deflection {settled:.6e} m, oil-column prediction {predicted:.6e} m ({:.3} %), then {spread:.2e} m over 1 s",
        100.0 * (settled - predicted).abs() / predicted.abs()
    );
    assert!(spread < 1e-6, "moved {spread:e} m over the last second");
    // Before the step it held its weight; only the 1e-16 m³/(s·Pa) internal leakage moves it.
    assert!(
        (t.x[100] - x0).abs() < 1e-8,
        "drifted {:e} m before the step",
        t.x[100] - x0
    );
}

/// Steady velocity at a constant opening from the orifice law, the areas and the friction model.
fn predicted_velocity(p: &CylinderParams, u: f64, load: f64) -> f64 {
    let c = &p.circuit;
    let (aa, ab) = (p.area_a(), p.area_b());
    let (c_in, c_out, a_in, a_out) = if u > 0.0 {
        (c.c_p1, c.c_n2, aa, ab)
    } else {
        (c.c_p2, c.c_n1, ab, aa)
    };
    // Force the actuator delivers at steady |v| (extending positive), minus what it must deliver.
    let excess = |s: f64| {
        let p_in = c.supply_pressure - (a_in * s / (c_in * u.abs())).powi(2);
        let p_out = c.return_pressure + (a_out * s / (c_out * u.abs())).powi(2);
        let l = 1.0 / (1.0 + (c.switching * s).powi(3));
        let (coulomb, viscous) = if u > 0.0 {
            (c.coulomb_pos, c.viscous_pos)
        } else {
            (c.coulomb_neg, c.viscous_neg)
        };
        let friction =
            (1.0 - l) * (coulomb + c.friction_offset * u.signum() + viscous * c.viscous_gain * s);
        let driving = if u > 0.0 {
            aa * p_in - ab * p_out - load
        } else {
            ab * p_in - aa * p_out + load
        };
        driving - friction
    };
    let (mut lo, mut hi) = (1e-6, 5.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi) * u.signum()
}

#[test]
fn constant_opening_gives_the_orifice_law_velocity() {
    let p = CylinderParams::default();
    for (u, load, x0) in [(0.3, 20e3, 0.05), (0.6, -10e3, 0.05), (-0.4, 15e3, 0.54)] {
        let sys = system(&p, 200.0, false);
        let start = sys.rest(x0, load, low_side(&p));
        let t = run(&sys, &start, &vec![u; 1000], &[load], DT, 20);
        assert!(all_finite(&t));
        let measured = t.v[1000];
        let predicted = predicted_velocity(&p, u, load);
        println!(
            "opening {u}: {measured:.6} m/s, orifice law {predicted:.6} m/s ({:.1e} relative)",
            ((measured - predicted) / predicted).abs()
        );
        assert!(
            ((measured - predicted) / predicted).abs() < 0.01,
            "u = {u}: {measured} m/s, orifice law {predicted} m/s"
        );
        // Not near an end stop, so the law applied throughout the window.
        assert!(t.x.iter().all(|&x| x > 0.0 && x < p.geometry.stroke));
    }
}

/// Full opening, closing at full speed, full reversal, closing again, with a heavy load: the
/// inertia drives each chamber in turn into its relief valve and the other towards cavitation.
fn violent_commands(dt: f64) -> Vec<f64> {
    let n = (1.4 / dt) as usize;
    (0..n)
        .map(|k| match k as f64 * dt {
            t if t < 0.3 => 1.0,
            t if t < 0.5 => 0.0,
            t if t < 0.9 => -1.0,
            _ => 0.0,
        })
        .collect()
}

fn leaky_params() -> CylinderParams {
    let mut p = CylinderParams::default();
    p.set("leakage", 1e-12).unwrap();
    for edge in [
        "null_leakage_p1",
        "null_leakage_n1",
        "null_leakage_p2",
        "null_leakage_n2",
    ] {
        p.set(edge, 3e-9).unwrap();
    }
    p
}

/// ∫ f(s) dg(s) by the trapezoid rule along sampled paths.
fn line_integral(f: &[f64], g: &[f64]) -> f64 {
    (1..f.len())
        .map(|i| 0.5 * (f[i] + f[i - 1]) * (g[i] - g[i - 1]))
        .sum()
}

#[test]
fn oil_volume_balance_of_each_chamber_closes() {
    let p = leaky_params();
    let sys = system(&p, 20000.0, false);
    let c = &sys.actuator.chambers;
    let dt = 2e-5;
    let start = sys.rest(0.5 * p.geometry.stroke, 0.0, low_side(&p));
    let t = run(&sys, &start, &violent_commands(dt), &[0.0], dt, 1);
    assert!(all_finite(&t));
    let last = t.t.len() - 1;
    let (va, vb): (Vec<f64>, Vec<f64>) = t.x.iter().map(|&x| c.volumes(x)).unzip();
    // Compression volume ∫ V/β_eff dp, from the sampled states alone.
    let compliance = |v: &[f64], p: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(p)
            .map(|(v, p)| v / c.fluid.effective_bulk_modulus(*p))
            .collect()
    };
    let stored_a = va[last] - va[0] + line_integral(&compliance(&va, &t.pa), &t.pa);
    let stored_b = vb[last] - vb[0] + line_integral(&compliance(&vb, &t.pb), &t.pb);
    let into_a = t.volume_valve_a[last] - t.volume_leakage[last] - t.volume_relief_a[last];
    let into_b = t.volume_valve_b[last] + t.volume_leakage[last] - t.volume_relief_b[last];
    let tolerance = 1e-9; // m³: the trapezoid rule's error at 20 µs samples
    println!(
        "volume balance: A {:.2e} m³, B {:.2e} m³ off, of {:.3e} and {:.3e} m³ exchanged",
        (into_a - stored_a).abs(),
        (into_b - stored_b).abs(),
        t.volume_valve_a[last].abs(),
        t.volume_valve_b[last].abs()
    );
    assert!(
        (into_a - stored_a).abs() < tolerance,
        "chamber A: {into_a:e} in, {stored_a:e} stored"
    );
    assert!(
        (into_b - stored_b).abs() < tolerance,
        "chamber B: {into_b:e} in, {stored_b:e} stored"
    );
    // Every term of the balance is large against the tolerance, so dropping one would fail.
    for (name, v) in [
        ("relief A", t.volume_relief_a[last]),
        ("relief B", t.volume_relief_b[last]),
        ("leakage", t.volume_leakage[last].abs()),
    ] {
        assert!(v > 100.0 * tolerance, "{name} passed only {v:e} m³");
    }
}

#[test]
fn reversing_and_closing_at_full_speed_stays_finite_and_inside_the_limits() {
    // Vertical loads up to half the cylinder's force at supply, and a 20 t horizontal mass.
    for (mass, gravity) in [(200.0, true), (5000.0, true), (20000.0, false)] {
        let p = CylinderParams::default();
        let sys = system(&p, mass, gravity);
        let start = sys.rest(0.5 * p.geometry.stroke, 0.0, low_side(&p));
        let t = run(&sys, &start, &violent_commands(DT), &[0.0], DT, 20);
        assert!(all_finite(&t), "mass {mass}: non-finite state");
        let p_max = t.pa.iter().chain(&t.pb).cloned().fold(f64::MIN, f64::max);
        let p_min = t.pa.iter().chain(&t.pb).cloned().fold(f64::MAX, f64::min);
        println!("reversing with {mass} kg: pressures in [{p_min:.0}, {p_max:.0}] Pa");
        assert!(
            p_max < p.circuit.relief_pressure + 20e5,
            "mass {mass}: {p_max:e} Pa"
        );
        // Absolute pressure stays above −0.01 bar: the cavitation model, not a clip, holds it.
        assert!(p_min > -1e3, "mass {mass}: {p_min:e} Pa");
    }
}

#[test]
fn end_stop_stops_the_piston() {
    let p = CylinderParams::default();
    let sys = system(&p, 500.0, false);
    let start = sys.rest(0.45, 0.0, low_side(&p));
    let t = run(&sys, &start, &vec![1.0; 2000], &[0.0], DT, 20);
    assert!(all_finite(&t));
    let stroke = p.geometry.stroke;
    let x_max = t.x.iter().cloned().fold(f64::MIN, f64::max);
    assert!(x_max > stroke, "never reached the stop");
    println!(
        "end stop: {:.2e} m past the stroke, then {:.1e} m/s",
        x_max - stroke,
        t.v[t.v.len() - 1]
    );
    assert!(x_max < stroke + 1e-3, "penetrated {:e} m", x_max - stroke);
    let last = t.x.len() - 1;
    assert!(t.v[last].abs() < 1e-4, "still moving at {} m/s", t.v[last]);
    // At rest on the stop, chamber A sits at supply and B at return: the stop takes the force.
    assert!((t.pa[last] - p.circuit.supply_pressure).abs() < 1e4);
    assert!((t.pb[last] - p.circuit.return_pressure).abs() < 1e4);
}

/// The default substeps are converged: quartering the step changes the step response by little.
#[test]
fn default_substeps_are_converged() {
    let p = CylinderParams::default();
    let sys = system(&p, 500.0, true);
    let start = sys.rest(0.5 * p.geometry.stroke, 0.0, low_side(&p));
    let commands: Vec<f64> = (0..1500)
        .map(|k| if (200..800).contains(&k) { 0.4 } else { 0.0 })
        .collect();
    let coarse = run(&sys, &start, &commands, &[0.0], DT, 20);
    let fine = run(&sys, &start, &commands, &[0.0], DT, 80);
    let dx = coarse
        .x
        .iter()
        .zip(&fine.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dp = coarse
        .pa
        .iter()
        .zip(&fine.pa)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(dx < 1e-7, "stroke differs by {dx:e} m");
    assert!(dp < 1e2, "pressure differs by {dp:e} Pa");
}

/// A command moves only the spool: the rates under a new command, from those under an old one
/// with the spool's redone, are a fresh evaluation's to the bit, in motion and in the stops.
#[test]
fn a_new_command_changes_only_the_spool_rates() {
    use dualarm_hydraulics::ActuatorState;
    use dualarm_hydraulics::friction::FrictionState;
    use dualarm_hydraulics::valve::SpoolState;
    let p = CylinderParams::default();
    let a = p.actuator();
    let stroke = p.geometry.stroke;
    for (k, x) in [-0.01, 0.2 * stroke, 0.7 * stroke, stroke + 0.004]
        .into_iter()
        .enumerate()
    {
        let s = ActuatorState {
            pa: 60e5 + 1e5 * k as f64,
            pb: 90e5 - 2e5 * k as f64,
            spool: SpoolState {
                position: 0.3 - 0.2 * k as f64,
                velocity: -4.0 + 3.0 * k as f64,
                reference: 0.25,
            },
            friction: FrictionState {
                bristle: 1e-5 * (k as f64 - 1.5),
                speed: 0.02,
            },
        };
        let xdot = 0.05 - 0.03 * k as f64;
        let old = a.derivative(&s, x, xdot, 0.2).rates;
        // Near the spool's reference, where the slew limiter passes the command's change on.
        for u in [0.27, 0.25, 0.22, 0.3] {
            let fresh = a.derivative(&s, x, xdot, u).rates;
            let bits = |r: ActuatorState| r.to_array().map(f64::to_bits);
            assert_eq!(bits(a.rates_under(&s, &old, u)), bits(fresh));
            assert_ne!(fresh.spool.reference, old.spool.reference);
        }
    }
}

/// The flat state is the state, in the order of its names, and a period of `advance` is a
/// period of `simulate`, to the bit.
#[test]
fn the_flat_state_round_trips_and_advance_is_simulate() {
    let p = CylinderParams::default();
    let sys = system(&p, 300.0, true);
    let mut start = sys.rest(0.2, 1e3, low_side(&p));
    start.v = 0.01;
    start.actuator.spool.reference = 0.3;
    start.actuator.friction.bristle = 1e-5;
    let flat = start.to_array();
    assert_eq!(Start::from_array(&flat), start);
    assert_eq!(
        flat[Start::NAMES.iter().position(|&n| n == "p_b").unwrap()],
        start.actuator.pb
    );
    let trace = run(&sys, &start, &[0.4], &[1e3], DT, 20);
    let mut state = start;
    sys.advance(&mut state, 0.4, 1e3, DT, 20);
    let samples = [
        trace.x[1],
        trace.v[1],
        trace.pa[1],
        trace.pb[1],
        trace.spool[1],
    ];
    let advanced = [
        state.x,
        state.v,
        state.actuator.pa,
        state.actuator.pb,
        state.actuator.spool.position,
    ];
    assert_eq!(samples.map(f64::to_bits), advanced.map(f64::to_bits));
}
