//! The linear parametrisation of rigid-body dynamics: Y θ = M V̇_r + C(ω) V_r + G (docs/theory.md §1.4).
//!
//! θ holds 13 inertial parameters of a body in its frame {A} (Zhu 2010, eqs. A.43–A.55):
//! `[m, m r_x, m r_y, m r_z, m r_x², m r_y², m r_z², m r_x r_y − I_xy, m r_x r_z − I_xz,
//! m r_y r_z − I_yz, I_xx, I_yy, I_zz]`, with r the centre of mass and I_·· the matrix elements of
//! the central inertia tensor in {A}. The parametrisation is not minimal (13 instead of 10), which
//! is what VDC adapts. The required velocity V_r and its derivative enter linearly; the measured
//! angular velocity ω sits inside C; g = ^A R_W ^W g_up is "gravity up" in body axes.

use crate::rigid_body::RigidBody;
use crate::spatial::{Twist, Wrench};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Number of inertial parameters per body.
pub const PARAMETERS: usize = 13;

/// The 13 inertial parameters θ.
pub type Parameters = SVector<f64, PARAMETERS>;

/// The 6 × 13 regressor Y.
pub type Regressor = SMatrix<f64, 6, PARAMETERS>;

impl RigidBody {
    /// θ of this body.
    pub fn parameters(&self) -> Parameters {
        let m = self.mass;
        let r = self.com;
        let i = &self.inertia;
        Parameters::from_column_slice(&[
            m,
            m * r.x,
            m * r.y,
            m * r.z,
            m * r.x * r.x,
            m * r.y * r.y,
            m * r.z * r.z,
            m * r.x * r.y - i[(0, 1)],
            m * r.x * r.z - i[(0, 2)],
            m * r.y * r.z - i[(1, 2)],
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
        ])
    }

    /// The body of parameters θ whose mass is positive (the centre of mass and the central inertia
    /// follow from θ_1..θ_4 and θ_8..θ_13; θ_5..θ_7 are then redundant and not used).
    pub fn from_parameters(theta: &Parameters) -> Self {
        let m = theta[0];
        let r = Vector3::new(theta[1], theta[2], theta[3]) / m;
        let ixy = m * r.x * r.y - theta[7];
        let ixz = m * r.x * r.z - theta[8];
        let iyz = m * r.y * r.z - theta[9];
        RigidBody {
            mass: m,
            com: r,
            inertia: Matrix3::new(
                theta[10], ixy, ixz, ixy, theta[11], iyz, ixz, iyz, theta[12],
            ),
        }
    }
}

/// Y(V_r, V̇_r, ω, g) of docs/theory.md §1.4, written out entry by entry.
pub fn regressor(vr: &Twist, dvr: &Twist, omega: &Vector3<f64>, g: &Vector3<f64>) -> Regressor {
    let (vrx, vry, vrz, wrx, wry, wrz) = (vr[0], vr[1], vr[2], vr[3], vr[4], vr[5]);
    let (ax, ay, az, dwx, dwy, dwz) = (dvr[0], dvr[1], dvr[2], dvr[3], dvr[4], dvr[5]);
    let (wx, wy, wz) = (omega.x, omega.y, omega.z);
    let mut y = Regressor::zeros();
    let y11 = ax + g.x - vry * wz + vrz * wy;
    let y21 = ay + g.y + vrx * wz - vrz * wx;
    let y31 = az + g.z - vrx * wy + vry * wx;
    let set = |y: &mut Regressor, r: usize, c: usize, v: f64| y[(r - 1, c - 1)] = v;
    set(&mut y, 1, 1, y11);
    set(&mut y, 1, 2, -wry * wy - wrz * wz);
    set(&mut y, 1, 3, -dwz + wrx * wy);
    set(&mut y, 1, 4, dwy + wrx * wz);
    set(&mut y, 2, 1, y21);
    set(&mut y, 2, 2, dwz + wry * wx);
    set(&mut y, 2, 3, -wrx * wx - wrz * wz);
    set(&mut y, 2, 4, -dwx + wry * wz);
    set(&mut y, 3, 1, y31);
    set(&mut y, 3, 2, -dwy + wrz * wx);
    set(&mut y, 3, 3, dwx + wrz * wy);
    set(&mut y, 3, 4, -wrx * wx - wry * wy);
    set(&mut y, 4, 3, y31);
    set(&mut y, 4, 4, -y21);
    set(&mut y, 4, 6, dwx + wrz * wy);
    set(&mut y, 4, 7, dwx - wry * wz);
    set(&mut y, 4, 8, -dwy + wrz * wx);
    set(&mut y, 4, 9, -dwz - wry * wx);
    set(&mut y, 4, 10, -wry * wy + wrz * wz);
    set(&mut y, 4, 11, dwx - wry * wz + wrz * wy);
    set(&mut y, 4, 12, -wry * wz);
    set(&mut y, 4, 13, wrz * wy);
    set(&mut y, 5, 2, -y31);
    set(&mut y, 5, 4, y11);
    set(&mut y, 5, 5, dwy - wrz * wx);
    set(&mut y, 5, 7, dwy + wrx * wz);
    set(&mut y, 5, 8, -dwx - wrz * wy);
    set(&mut y, 5, 9, wrx * wx - wrz * wz);
    set(&mut y, 5, 10, -dwz + wrx * wy);
    set(&mut y, 5, 11, wrx * wz);
    set(&mut y, 5, 12, dwy + wrx * wz - wrz * wx);
    set(&mut y, 5, 13, -wrz * wx);
    set(&mut y, 6, 2, y21);
    set(&mut y, 6, 3, -y11);
    set(&mut y, 6, 5, dwz + wry * wx);
    set(&mut y, 6, 6, dwz - wrx * wy);
    set(&mut y, 6, 8, -wrx * wx + wry * wy);
    set(&mut y, 6, 9, -dwx + wry * wz);
    set(&mut y, 6, 10, -dwy - wrx * wz);
    set(&mut y, 6, 11, -wrx * wy);
    set(&mut y, 6, 12, wry * wx);
    set(&mut y, 6, 13, dwz - wrx * wy + wry * wx);
    y
}

/// Y θ and Yᵀ e over the entries of [`regressor`] that are not identically zero, listed once
/// column by column: each sum takes its terms in the order a dense product does, so the numbers
/// are the dense products', from 42 multiplications instead of 78. Written out with literal
/// indices, the sums stay in registers (a loop over a table of the indices ran the whole arm
/// tick slower than the dense products).
macro_rules! over_structure {
    ($(($r:literal, $c:literal)),* $(,)?) => {
        /// The entries (row, column) of [`regressor`] that are not identically zero, column by
        /// column: 42 of its 78.
        pub const STRUCTURE: [(usize, usize); 42] = [$(($r, $c)),*];

        /// Y θ over [`STRUCTURE`], each row's terms in column order: the model part of eq. (21)'s
        /// required net force (§1.4).
        pub fn regressor_times(y: &Regressor, theta: &Parameters) -> Wrench {
            let mut f = Wrench::zeros();
            $(f[$r] += y[($r, $c)] * theta[$c];)*
            f
        }

        /// Yᵀ e over [`STRUCTURE`], each entry's terms in row order: the adaptation signal of
        /// §1.5.
        pub fn regressor_transpose_times(y: &Regressor, e: &Twist) -> Parameters {
            let mut s = Parameters::zeros();
            $(s[$c] += y[($r, $c)] * e[$r];)*
            s
        }
    };
}

over_structure!(
    (0, 0),
    (1, 0),
    (2, 0),
    (0, 1),
    (1, 1),
    (2, 1),
    (4, 1),
    (5, 1),
    (0, 2),
    (1, 2),
    (2, 2),
    (3, 2),
    (5, 2),
    (0, 3),
    (1, 3),
    (2, 3),
    (3, 3),
    (4, 3),
    (4, 4),
    (5, 4),
    (3, 5),
    (5, 5),
    (3, 6),
    (4, 6),
    (3, 7),
    (4, 7),
    (5, 7),
    (3, 8),
    (4, 8),
    (5, 8),
    (3, 9),
    (4, 9),
    (5, 9),
    (3, 10),
    (4, 10),
    (5, 10),
    (3, 11),
    (4, 11),
    (5, 11),
    (3, 12),
    (4, 12),
    (5, 12),
);
