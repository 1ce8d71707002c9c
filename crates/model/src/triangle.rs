//! The triangle closed chain of a cylinder-driven revolute joint (the paper's CC1–CC3, docs/theory.md §1.7).
//!
//! The barrel is pinned to the inboard link at a, the rod to the outboard link at b; the joint
//! rotates about z. In the joint's frame before its rotation (fixed to the inboard link), with
//! w(q) = R_z(q) b and the cylinder vector d(q) = w − a (in the xy plane, a_z = b_z):
//! ```text
//! l = |d|                 cylinder length (pin to pin); stroke x = l − l_0
//! ψ = atan2(d_y, d_x)     barrel angle, about z at pin a
//! d′ = ẑ × w,  d″ = −w    (planar parts)
//! l′ = d·d′/l,  l″ = (d′·d′ + d·d″)/l − (d·d′)²/l³
//! ψ′ = n/l²,  n = d_x d′_y − d_y d′_x,  ψ″ = n′/l² − 2 n (d·d′)/l⁴,  n′ = d_x d″_y − d_y d″_x
//! ```
//! l′ = dx/dq is the exact lever arm: a piston force f gives the joint torque τ = f·l′.
//!
//! The barrel's rotation needs only (cos ψ, sin ψ) = d / l, so the state keeps that direction and
//! leaves ψ itself (an atan2) to whoever asks for it.

use crate::body_tree::Coordinate;
use nalgebra::{Vector2, Vector3};

/// Pin positions of a cylinder across one revolute joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Barrel pin a, in the joint frame before its rotation (fixed to the inboard link) (m).
    pub barrel_pin: Vector3<f64>,
    /// Rod pin b, in the outboard link's frame (m).
    pub rod_pin: Vector3<f64>,
}

/// The barrel angle ψ(q) about z at the barrel pin: its direction and its derivatives in q.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarrelAngle {
    /// cos ψ = d_x / l.
    pub cos: f64,
    /// sin ψ = d_y / l.
    pub sin: f64,
    /// dψ/dq.
    pub d1: f64,
    /// d²ψ/dq².
    pub d2: f64,
}

impl BarrelAngle {
    /// ψ itself (rad).
    pub fn value(&self) -> f64 {
        self.sin.atan2(self.cos)
    }
}

/// Cylinder length and barrel angle with their derivatives in the joint angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriangleState {
    /// Pin-to-pin length l(q).
    pub length: Coordinate,
    /// Barrel angle ψ(q) about z at the barrel pin.
    pub angle: BarrelAngle,
}

impl Triangle {
    /// Length and barrel angle at joint angle `q`.
    pub fn at(&self, q: f64) -> TriangleState {
        let (s, c) = crate::angle::sin_cos(q);
        self.at_turn(c, s)
    }

    /// [`Triangle::at`] from cos q and sin q (an arm model computes them once for the link and the
    /// triangle of each joint).
    pub fn at_turn(&self, c: f64, s: f64) -> TriangleState {
        let b = Vector2::new(self.rod_pin.x, self.rod_pin.y);
        let w = Vector2::new(c * b.x - s * b.y, s * b.x + c * b.y);
        let d = w - Vector2::new(self.barrel_pin.x, self.barrel_pin.y);
        let d1 = Vector2::new(-w.y, w.x);
        let d2 = -w;
        let l = d.norm();
        let dd1 = d.dot(&d1);
        let n = d.x * d1.y - d.y * d1.x;
        let n1 = d.x * d2.y - d.y * d2.x;
        let l2 = l * l;
        TriangleState {
            length: Coordinate {
                value: l,
                d1: dd1 / l,
                d2: (d1.dot(&d1) + d.dot(&d2)) / l - dd1 * dd1 / (l2 * l),
            },
            angle: BarrelAngle {
                cos: d.x / l,
                sin: d.y / l,
                d1: n / l2,
                d2: n1 / l2 - 2.0 * n * dd1 / (l2 * l2),
            },
        }
    }
}
