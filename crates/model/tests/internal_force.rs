//! The grasp-wrench decomposition (eqs. 6, 7, 12) and the internal-force optimum (eq. 26).
#![allow(missing_docs)]

use dualarm_model::internal_force::{
    Weight, grasp_wrenches, internal_wrench, net_wrench, optimal_internal_map,
    optimal_internal_wrench,
};
use dualarm_model::{Pose, Wrench};
use nalgebra::{Rotation3, SVector, Vector3};

fn grasp(angle: f64, x: f64) -> nalgebra::Matrix6<f64> {
    Pose::new(
        Rotation3::from_scaled_axis(Vector3::new(0.3, angle, -0.2)),
        Vector3::new(x, 0.1, -0.05),
    )
    .u()
}

#[test]
fn decomposition_round_trips() {
    let (u1, u2) = (grasp(1.2, -0.4), grasp(-1.0, 0.45));
    let f_net = Wrench::new(10.0, -20.0, 3950.0, 5.0, -40.0, 7.0);
    let eta = Wrench::new(-3.0, 100.0, 2.0, 800.0, -1.0, 4.0);
    let (f1, f2) = grasp_wrenches(&u1, &u2, &f_net, &eta);
    assert!((net_wrench(&u1, &u2, &f1, &f2) - f_net).norm() < 1e-9);
    assert!((internal_wrench(&u1, &u2, &f1, &f2) - eta).norm() < 1e-9);
}

#[test]
fn the_optimum_minimises_the_weighted_contact_wrenches() {
    let (u1, u2) = (grasp(1.2, -0.4), grasp(-1.0, 0.45));
    let f_net = Wrench::new(10.0, -20.0, 3950.0, 5.0, -40.0, 7.0);
    let w = Weight::from_diagonal(&SVector::<f64, 12>::from_fn(|i, _| 1.0 + 0.3 * i as f64));
    let cost = |eta: &Wrench| {
        let (f1, f2) = grasp_wrenches(&u1, &u2, &f_net, eta);
        let mut ft = SVector::<f64, 12>::zeros();
        ft.fixed_rows_mut::<6>(0).copy_from(&f1);
        ft.fixed_rows_mut::<6>(6).copy_from(&f2);
        (ft.transpose() * w * ft)[0]
    };
    let best = optimal_internal_wrench(&u1, &u2, &f_net, &w).unwrap();
    let c0 = cost(&best);
    for k in 0..6 {
        for h in [-1.0, 1.0, -1e-3, 1e-3] {
            let mut e = best;
            e[k] += h;
            assert!(cost(&e) > c0, "component {k}, step {h}");
        }
    }
    assert!(optimal_internal_wrench(&u1, &u2, &f_net, &(-w)).is_none());
    let mut indefinite = Weight::identity();
    indefinite[(11, 11)] = -0.1;
    assert!(optimal_internal_wrench(&u1, &u2, &f_net, &indefinite).is_none());
    let mut asymmetric = Weight::identity() * 3.0;
    asymmetric[(0, 5)] = 1.0;
    assert!(optimal_internal_wrench(&u1, &u2, &f_net, &asymmetric).is_none());
}

/// The linear map of eq. (26) gives the optimum of every net wrench, for a general SPD W, and
/// refuses an indefinite W as eq. (26) does.
#[test]
fn optimal_internal_map_is_eq_26_for_every_net_wrench() {
    let (u1, u2) = (grasp(0.7, -0.4), grasp(-0.9, 0.45));
    let a = Weight::from_fn(|i, j| ((i * 13 + j * 7) as f64 * 0.31).sin());
    let w = a * a.transpose() + Weight::identity() * 0.5;
    let n = optimal_internal_map(&u1, &u2, &w).unwrap();
    for f in [
        Wrench::new(10.0, -20.0, 3950.0, 5.0, -40.0, 7.0),
        Wrench::new(-300.0, 80.0, -12.0, 600.0, 2.0, -90.0),
    ] {
        let direct = optimal_internal_wrench(&u1, &u2, &f, &w).unwrap();
        assert!((n * f - direct).norm() < 1e-10 * direct.norm());
    }
    assert!(optimal_internal_map(&u1, &u2, &(-w)).is_none());
}
