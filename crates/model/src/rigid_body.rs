//! Rigid-body dynamics in a body frame (docs/theory.md §1.3).
//!
//! For a body with mass m, centre of mass r and central inertia I (both in a body-fixed frame {A}):
//! ```text
//! M_A = [ m I3     −m (r×)        ]     C_A(ω) = [ m (ω×)        −m (ω×)(r×)                      ]
//!       [ m (r×)   I − m (r×)(r×) ]              [ m (r×)(ω×)    −m (r×)(ω×)(r×) + I (ω×) + (ω×) I ]
//! G_A = [ m ^A R_W g_up ; m (r×) ^A R_W g_up ]
//! M_A d/dt(^A V) + C_A(^A ω) ^A V + G_A = ^A F*   (the net wrench on the body at {A}'s origin)
//! ```
//! with g_up the negative of the gravitational acceleration (pointing up), as VDC writes it.

use crate::spatial::{Twist, Wrench, skew};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Inertial parameters of a rigid body in one of its frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass m (kg).
    pub mass: f64,
    /// Centre of mass r in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in body-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl RigidBody {
    /// A body with no mass.
    pub fn massless() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// The spatial mass matrix M_A.
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let rx = skew(&self.com);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * rx));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * rx));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.inertia - m * rx * rx));
        out
    }

    /// The velocity-product matrix C_A(ω), skew-symmetric.
    pub fn coriolis_matrix(&self, omega: &Vector3<f64>) -> Matrix6<f64> {
        let m = self.mass;
        let rx = skew(&self.com);
        let wx = skew(omega);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(m * wx));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * wx * rx));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * rx * wx));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-m * rx * wx * rx + self.inertia * wx + wx * self.inertia));
        out
    }

    /// The gravity term G_A for `g_up` (the negative of gravity) given in body axes.
    pub fn gravity_wrench(&self, g_up_body: &Vector3<f64>) -> Wrench {
        let f = self.mass * g_up_body;
        let m = self.com.cross(&f);
        Wrench::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Net wrench ^A F* = M V̇ + C(ω) V + G for twist `v`, its body-frame derivative `vdot` and
    /// `g_up` in body axes.
    pub fn net_wrench(&self, v: &Twist, vdot: &Twist, g_up_body: &Vector3<f64>) -> Wrench {
        let omega = v.fixed_rows::<3>(3).into_owned();
        self.mass_matrix() * vdot
            + self.coriolis_matrix(&omega) * v
            + self.gravity_wrench(g_up_body)
    }

    /// Kinetic energy ½ Vᵀ M V.
    pub fn kinetic_energy(&self, v: &Twist) -> f64 {
        0.5 * v.dot(&(self.mass_matrix() * v))
    }

    /// This body with its mass and inertia scaled by `factor` (the centre of mass stays): a share
    /// of it, or a nominal model's uncertain copy.
    pub fn scaled(&self, factor: f64) -> RigidBody {
        RigidBody {
            mass: self.mass * factor,
            com: self.com,
            inertia: self.inertia * factor,
        }
    }

    /// Two bodies described in the same frame, welded into one (parallel-axis theorem).
    pub fn combined(&self, other: &RigidBody) -> RigidBody {
        let mass = self.mass + other.mass;
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shifted = |b: &RigidBody| {
            let d = b.com - com;
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        RigidBody {
            mass,
            com,
            inertia: shifted(self) + shifted(other),
        }
    }

    /// The same body described in a frame {B} whose pose in {A} is (`rotation`, `translation`).
    pub fn in_frame(&self, rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Self {
        let rt = rotation.transpose();
        Self {
            mass: self.mass,
            com: rt * (self.com - translation),
            inertia: rt * self.inertia * rotation,
        }
    }
}
