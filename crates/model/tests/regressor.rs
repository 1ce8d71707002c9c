//! The regressor identity Y θ = M V̇_r + C(ω) V_r + G on random bodies and motions.
#![allow(missing_docs)]

mod common;
use common::Rng;
use dualarm_model::RigidBody;
use dualarm_model::regressor::{
    STRUCTURE, regressor, regressor_products, regressor_times, regressor_transpose_times,
};
use nalgebra::Vector6;

fn twist(rng: &mut Rng) -> Vector6<f64> {
    Vector6::from_fn(|_, _| rng.uniform(-2.0, 2.0))
}

#[test]
fn regressor_times_parameters_is_the_rigid_body_dynamics() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for _ in 0..200 {
        let body: RigidBody = rng.body();
        let (vr, dvr, g) = (twist(&mut rng), twist(&mut rng), rng.vector(9.81));
        let omega = rng.vector(1.0);
        let y = regressor(&vr, &dvr, &omega, &g);
        let lhs = y * body.parameters();
        let rhs =
            body.mass_matrix() * dvr + body.coriolis_matrix(&omega) * vr + body.gravity_wrench(&g);
        assert!(
            (lhs - rhs).norm() < 1e-10 * rhs.norm(),
            "{lhs:?} vs {rhs:?}"
        );
        let back = RigidBody::from_parameters(&body.parameters());
        assert!(
            (back.com - body.com).norm() < 1e-12 && (back.inertia - body.inertia).norm() < 1e-10
        );
    }
}

/// The products over the regressor's structure equal the dense products (to the bit, but for the
/// sign of an exactly zero sum), every entry outside the structure is zero (an entry added to
/// the regressor but not to the structure fails here), and the products from the entries as they
/// are computed are those of the built regressor, bit for bit, for a body alone and for each of
/// two bodies side by side.
#[test]
fn sparse_regressor_products_are_the_dense_ones() {
    let mut rng = Rng(0x5eed_0f5b_a25e);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for _ in 0..200 {
        let inputs: [_; 2] = std::array::from_fn(|_| {
            let (vr, dvr, g) = (twist(&mut rng), twist(&mut rng), rng.vector(9.81));
            let omega = rng.vector(1.0);
            let theta = rng.body().parameters();
            let e = twist(&mut rng);
            (vr, dvr, omega, g, theta, e)
        });
        let mut dense = vec![];
        for (vr, dvr, omega, g, theta, e) in &inputs {
            let y = regressor(vr, dvr, omega, g);
            let mut outside = y;
            for &(r, c) in &STRUCTURE {
                assert_ne!(y[(r, c)], 0.0, "({r}, {c}) is zero on random inputs");
                outside[(r, c)] = 0.0;
            }
            assert_eq!(outside.norm(), 0.0);
            assert_eq!(regressor_times(&y, theta), y * theta);
            assert_eq!(regressor_transpose_times(&y, e), y.tr_mul(e));
            dense.push((
                bits(regressor_times(&y, theta).as_slice()),
                bits(regressor_transpose_times(&y, e).as_slice()),
            ));
        }
        let [a, b] = &inputs;
        let pair = regressor_products(
            [&a.0, &b.0],
            [&a.1, &b.1],
            [&a.2, &b.2],
            [&a.3, &b.3],
            [&a.4, &b.4],
            [&a.5, &b.5],
        );
        let [alone] = regressor_products([&a.0], [&a.1], [&a.2], [&a.3], [&a.4], [&a.5]);
        for ((f, s), (f_dense, s_dense)) in [pair[0], pair[1], alone]
            .iter()
            .zip([&dense[0], &dense[1], &dense[0]])
        {
            assert_eq!(&bits(f.as_slice()), f_dense);
            assert_eq!(&bits(s.as_slice()), s_dense);
        }
    }
}

/// Welding two bodies adds their spatial inertias: M(a ⊕ b) = M(a) + M(b) in a common frame.
#[test]
fn combined_bodies_add_their_spatial_inertias() {
    let mut rng = Rng(99);
    for _ in 0..50 {
        let (a, b): (RigidBody, RigidBody) = (rng.body(), rng.body());
        let sum = a.mass_matrix() + b.mass_matrix();
        assert!((a.combined(&b).mass_matrix() - sum).norm() < 1e-10 * sum.norm());
    }
}
