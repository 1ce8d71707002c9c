//! The regressor identity Y θ = M V̇_r + C(ω) V_r + G on random bodies and motions.
#![allow(missing_docs)]

use dualarm_vdc_core::RigidBody;
use dualarm_vdc_core::regressor::regressor;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

struct Rng(u64);
impl Rng {
    fn u(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn v3(&mut self) -> Vector3<f64> {
        Vector3::new(self.u(-1.0, 1.0), self.u(-1.0, 1.0), self.u(-1.0, 1.0))
    }
    fn v6(&mut self) -> Vector6<f64> {
        Vector6::from_fn(|_, _| self.u(-2.0, 2.0))
    }
}

#[test]
fn regressor_times_parameters_is_the_rigid_body_dynamics() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for _ in 0..200 {
        let r = Rotation3::from_scaled_axis(rng.v3() * 2.0);
        let d = Matrix3::from_diagonal(&Vector3::new(
            rng.u(0.5, 3.0),
            rng.u(0.5, 3.0),
            rng.u(0.5, 3.0),
        ));
        let body = RigidBody {
            mass: rng.u(1.0, 50.0),
            com: rng.v3() * 0.5,
            inertia: r * d * r.transpose(),
        };
        let (vr, dvr, g) = (rng.v6(), rng.v6(), rng.v3() * 9.81);
        let omega = rng.v3();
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

/// Welding two bodies adds their spatial inertias: M(a ⊕ b) = M(a) + M(b) in a common frame.
#[test]
fn combined_bodies_add_their_spatial_inertias() {
    let mut rng = Rng(99);
    for _ in 0..50 {
        let body = |rng: &mut Rng| {
            let r = Rotation3::from_scaled_axis(rng.v3() * 2.0);
            let d = Matrix3::from_diagonal(&Vector3::new(
                rng.u(0.5, 3.0),
                rng.u(0.5, 3.0),
                rng.u(0.5, 3.0),
            ));
            RigidBody {
                mass: rng.u(1.0, 50.0),
                com: rng.v3(),
                inertia: r * d * r.transpose(),
            }
        };
        let (a, b) = (body(&mut rng), body(&mut rng));
        let sum = a.mass_matrix() + b.mass_matrix();
        assert!((a.combined(&b).mass_matrix() - sum).norm() < 1e-10 * sum.norm());
    }
}
