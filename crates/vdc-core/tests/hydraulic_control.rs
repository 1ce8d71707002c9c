//! The actuator regressors against the plant model, and the inverse valve map.
#![allow(missing_docs)]

use dualarm_hydraulics::valve::SpoolState;
use dualarm_hydraulics::{ActuatorState, CylinderParams, RotaryParams};
use dualarm_vdc_core::hydraulic_control::{ActuatorGeometry, CylinderParameters, ValveParameters};

fn geometry(a: &dualarm_hydraulics::Actuator) -> ActuatorGeometry {
    let c = &a.chambers;
    ActuatorGeometry {
        area_a: c.area_a,
        area_b: c.area_b,
        stroke: c.stroke,
        dead_volume_a: c.dead_volume_a,
        dead_volume_b: c.dead_volume_b,
        supply_pressure: a.supply.supply_pressure,
        return_pressure: a.supply.return_pressure,
        transition_pressure: a.valve.transition_pressure,
    }
}

/// Y_d(ḟ_p) θ_d = Y_v(u) θ_v for the plant's own pressure dynamics, both signs of u, cylinder
/// and vane, with leakage.
#[test]
fn cylinder_and_valve_regressors_agree_with_the_plant() {
    let mut cyl = CylinderParams::default();
    cyl.set("leakage", 3e-12).unwrap();
    cyl.set("c_n1", 5e-7).unwrap();
    cyl.set("c_p2", 7e-7).unwrap();
    let mut rot = RotaryParams::default();
    rot.set("leakage", 2e-12).unwrap();
    for a in [cyl.actuator(), rot.actuator()] {
        let g = geometry(&a);
        let theta_d = CylinderParameters::new(
            1.0 / a.chambers.fluid.bulk_modulus,
            g.area_a,
            g.area_b,
            a.chambers.leakage,
        );
        let v = &a.valve.flow;
        let theta_v = ValveParameters::new(v.p1, v.n1, v.p2, v.n2);
        for (u, x, xdot, pa, pb) in [
            (0.4, 0.3 * g.stroke, 0.05, 90e5, 40e5),
            (-0.7, 0.6 * g.stroke, -0.08, 120e5, 60e5),
            (0.9, 0.1 * g.stroke, 0.2, 11e5, 185e5),
            (-0.2, 0.9 * g.stroke, 0.0, 60e5, 60.2e5),
        ] {
            let s = ActuatorState {
                pa,
                pb,
                spool: SpoolState {
                    position: u,
                    ..Default::default()
                },
                ..Default::default()
            };
            let d = a.derivative(&s, x, xdot, 0.0);
            let fdot = g.area_a * d.rates.pa - g.area_b * d.rates.pb;
            let lhs = g.cylinder_regressor(x, xdot, pa, pb, fdot).dot(&theta_d);
            let rhs = g.valve_regressor(x, pa, pb, u).dot(&theta_v);
            assert!(
                (lhs - rhs).abs() < 1e-12 * rhs.abs().max(1e-9),
                "u = {u}: {lhs} vs {rhs}"
            );
        }
    }
}

#[test]
fn inverse_valve_map_recovers_the_required_flow_term() {
    let a = CylinderParams::default().actuator();
    let g = geometry(&a);
    let theta = ValveParameters::new(6.1e-7, 5.2e-7, 6.6e-7, 5.9e-7);
    for (u_fr, x, pa, pb) in [
        (3e-3, 0.2, 80e5, 50e5),
        (-2e-3, 0.4, 150e5, 30e5),
        (1e-4, 0.05, 189e5, 11e5),
    ] {
        let u = g.inverse_valve_map(x, pa, pb, u_fr, &theta);
        let back = g.valve_regressor(x, pa, pb, u).dot(&theta);
        assert!(
            (back - u_fr).abs() < 1e-12 * u_fr.abs(),
            "{u_fr} -> {u} -> {back}"
        );
        assert_eq!(u.signum(), u_fr.signum());
    }
}
