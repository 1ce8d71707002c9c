//! A projection that keeps θ̂_O a physically consistent body (docs/theory.md §5.9), a departure
//! from the paper's per-parameter box ([`crate::adaptation`]) behind
//! `controller.object.projection = "consistent"`.
//!
//! The box bounds each of the 13 parameters alone: the first moments m r to ±(high · m₀) b, which
//! lets the centre of mass r = (m r)/m reach several times b when m̂ is below its upper bound, and
//! the central inertias independently, which can break the triangle inequalities of the principal
//! moments. After the box's step this projection reads θ̂ as a body (m, r, I_c), and only if it is
//! none within the bounds moves it to the nearest one it knows:
//! ```text
//! r_k ← clamp(r_k, −b, b)                                     each axis (the box's com_bound_m)
//! λ_k ← max(λ_k, λ_min)        I_c = V diag(λ) Vᵀ              λ_min: the smallest inertia bound
//! λ ← λ + δ/3 (1, 1, −1)   if λ₁ + λ₂ < λ₃, δ = λ₃ − λ₁ − λ₂   (λ sorted: the Euclidean step
//!                                                              onto the triangle's plane)
//! ```
//! and writes m r and I_c back into θ (the first moments, the products m r_i r_j − I_ij and the
//! central inertias; the mass is the box's, positive; the second moments m r², which the body
//! does not use, stay the box's). A body already consistent is returned bit for bit, so runs that
//! never leave the set are the box's runs.

use dualarm_model::RigidBody;
use dualarm_model::regressor::Parameters;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// The consistent set of θ̂_O the projection keeps it in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentBody {
    /// How far the centre of mass may sit from {O} in each axis (m): `com_bound_m`.
    pub com_bound: f64,
    /// The smallest principal moment of the central inertia (kg·m², > 0).
    pub inertia_floor: f64,
}

/// The principal moments' triangle inequality is kept with this relative slack, so that the
/// rounding of V diag(λ) Vᵀ leaves the body inside rather than on the boundary.
const TRIANGLE_SLACK: f64 = 1e-9;

impl ConsistentBody {
    /// Moves `theta` to a consistent body if it is none (see the module); `true` if it moved.
    pub fn project(&self, theta: &mut Parameters) -> bool {
        let m = theta[0];
        if m.is_nan() || m <= 0.0 {
            // The box keeps the mass above a positive bound; a non-positive or NaN mass is no
            // body to read, and the loop's watch stops the run on what follows.
            return false;
        }
        let body = RigidBody::from_parameters(theta);
        // A few ulps inside the bound: the reading r = (m r)/m of a first moment m · b can round
        // above b.
        let b = self.com_bound * (1.0 - 4.0 * f64::EPSILON);
        let com = body.com.map(|r| {
            if r.abs() > self.com_bound {
                r.clamp(-b, b)
            } else {
                r
            }
        });
        let moved_com = com != body.com;
        let inertia = self.consistent_inertia(&body.inertia);
        if !moved_com && inertia.is_none() {
            return false;
        }
        let i = inertia.unwrap_or(body.inertia);
        for k in 0..3 {
            if com[k] != body.com[k] {
                theta[1 + k] = m * com[k];
            }
        }
        theta[7] = m * com.x * com.y - i[(0, 1)];
        theta[8] = m * com.x * com.z - i[(0, 2)];
        theta[9] = m * com.y * com.z - i[(1, 2)];
        theta[10] = i[(0, 0)];
        theta[11] = i[(1, 1)];
        theta[12] = i[(2, 2)];
        true
    }

    /// `inertia` with its principal moments at or above the floor and within the triangle
    /// inequality; `None` when it already is.
    fn consistent_inertia(&self, inertia: &Matrix3<f64>) -> Option<Matrix3<f64>> {
        let eigen = SymmetricEigen::new(*inertia);
        let mut lambda = eigen.eigenvalues;
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| lambda[a].total_cmp(&lambda[b]));
        let [a, b, c] = order;
        let triangle = |l: &Vector3<f64>| l[a] + l[b] - l[c] >= -TRIANGLE_SLACK * l.sum().abs();
        if lambda.min() >= self.inertia_floor && triangle(&lambda) {
            return None;
        }
        lambda = lambda.map(|l| l.max(self.inertia_floor));
        let excess = lambda[c] - lambda[a] - lambda[b];
        if excess > 0.0 {
            let step = (excess + TRIANGLE_SLACK * lambda.sum()) / 3.0;
            lambda[a] += step;
            lambda[b] += step;
            lambda[c] -= step;
        }
        let v = eigen.eigenvectors;
        let i = v * Matrix3::from_diagonal(&lambda) * v.transpose();
        // Symmetric to the last bit: the products are read from the upper triangle.
        Some((i + i.transpose()) * 0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(mass: f64, com: [f64; 3], inertia: Matrix3<f64>) -> Parameters {
        RigidBody {
            mass,
            com: com.into(),
            inertia,
        }
        .parameters()
    }

    const SET: ConsistentBody = ConsistentBody {
        com_bound: 0.1,
        inertia_floor: 1.0,
    };

    #[test]
    fn a_consistent_body_is_left_bit_for_bit() {
        let mut theta = body(
            400.0,
            [0.05, -0.02, 0.09],
            Matrix3::new(20.0, 1.0, 0.5, 1.0, 18.0, -0.3, 0.5, -0.3, 25.0),
        );
        let before = theta;
        assert!(!SET.project(&mut theta));
        assert_eq!(theta.map(f64::to_bits), before.map(f64::to_bits));
    }

    #[test]
    fn the_centre_of_mass_is_clamped_and_the_central_inertia_kept() {
        let inertia = Matrix3::new(20.0, 1.0, 0.5, 1.0, 18.0, -0.3, 0.5, -0.3, 25.0);
        let mut theta = body(400.0, [0.3, -0.02, -0.25], inertia);
        assert!(SET.project(&mut theta));
        let b = RigidBody::from_parameters(&theta);
        assert_eq!(b.mass, 400.0);
        assert!((b.com - Vector3::new(0.1, -0.02, -0.1)).norm() < 1e-15);
        assert!(b.com.x <= 0.1 && b.com.z >= -0.1);
        assert!((b.inertia - inertia).norm() < 1e-12);
    }

    #[test]
    fn the_principal_moments_are_floored_and_made_a_triangle() {
        // λ = (0.2, 2, 9): below the floor and 1 + 2 < 9.
        let mut theta = body(
            400.0,
            [0.0, 0.0, 0.0],
            Matrix3::from_diagonal(&Vector3::new(9.0, 0.2, 2.0)),
        );
        assert!(SET.project(&mut theta));
        let i = RigidBody::from_parameters(&theta).inertia;
        let mut l: Vec<f64> = SymmetricEigen::new(i).eigenvalues.iter().copied().collect();
        l.sort_by(f64::total_cmp);
        assert!(l[0] >= 1.0 - 1e-12);
        assert!(l[0] + l[1] >= l[2]);
        // The Euclidean step from (1, 2, 9): δ = 6, so (3, 4, 7), up to the slack.
        for (got, want) in l.iter().zip([3.0, 4.0, 7.0]) {
            assert!((got - want).abs() < 1e-6, "{l:?}");
        }
        // The largest moment stays about the axis it was about.
        assert!(i[(0, 0)] > i[(1, 1)] && i[(0, 0)] > i[(2, 2)]);
    }
}
