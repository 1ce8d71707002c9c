//! The linear parametrisation of rigid-body dynamics: Y θ = M V̇_r + C(ω) V_r + G (docs/theory.md §1.4).
//!
//! θ holds 13 inertial parameters of a body in its frame {A} (Zhu 2010, eqs. A.43–A.55):
//! `[m, m r_x, m r_y, m r_z, m r_x², m r_y², m r_z², m r_x r_y − I_xy, m r_x r_z − I_xz,
//! m r_y r_z − I_yz, I_xx, I_yy, I_zz]`, with r the centre of mass and I_·· the matrix elements of
//! the central inertia tensor in {A}. The parametrisation is not minimal (13 instead of 10), which
//! is what VDC adapts. The required velocity V_r and its derivative enter linearly; the measured
//! angular velocity ω sits inside C; g = ^A R_W ^W g_up is "gravity up" in body axes.

use crate::lanes::Lanes;
use crate::rigid_body::RigidBody;
use crate::spatial::{Twist, Wrench};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::ops::{Add, Mul, Neg, Sub};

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

/// The entries of Y(V_r, V̇_r, ω, g) that are not identically zero, in [`STRUCTURE`]'s order
/// (column by column), written out one by one (docs/theory.md §1.4), of one body's numbers (`f64`)
/// or of several bodies' side by side ([`Lanes`]).
#[inline(always)]
fn entries<T>(vr: &[T; 6], dvr: &[T; 6], omega: &[T; 3], g: &[T; 3]) -> [T; 42]
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T> + Neg<Output = T>,
{
    let [vrx, vry, vrz, wrx, wry, wrz] = *vr;
    let [ax, ay, az, dwx, dwy, dwz] = *dvr;
    let [wx, wy, wz] = *omega;
    let [gx, gy, gz] = *g;
    let y11 = ax + gx - vry * wz + vrz * wy;
    let y21 = ay + gy + vrx * wz - vrz * wx;
    let y31 = az + gz - vrx * wy + vry * wx;
    [
        // column 1: m
        y11,
        y21,
        y31,
        // column 2: m r_x
        -wry * wy - wrz * wz,
        dwz + wry * wx,
        -dwy + wrz * wx,
        -y31,
        y21,
        // column 3: m r_y
        -dwz + wrx * wy,
        -wrx * wx - wrz * wz,
        dwx + wrz * wy,
        y31,
        -y11,
        // column 4: m r_z
        dwy + wrx * wz,
        -dwx + wry * wz,
        -wrx * wx - wry * wy,
        -y21,
        y11,
        // column 5: m r_x²
        dwy - wrz * wx,
        dwz + wry * wx,
        // column 6: m r_y²
        dwx + wrz * wy,
        dwz - wrx * wy,
        // column 7: m r_z²
        dwx - wry * wz,
        dwy + wrx * wz,
        // column 8: m r_x r_y − I_xy
        -dwy + wrz * wx,
        -dwx - wrz * wy,
        -wrx * wx + wry * wy,
        // column 9: m r_x r_z − I_xz
        -dwz - wry * wx,
        wrx * wx - wrz * wz,
        -dwx + wry * wz,
        // column 10: m r_y r_z − I_yz
        -wry * wy + wrz * wz,
        -dwz + wrx * wy,
        -dwy - wrx * wz,
        // column 11: I_xx
        dwx - wry * wz + wrz * wy,
        wrx * wz,
        -wrx * wy,
        // column 12: I_yy
        -wry * wz,
        dwy + wrx * wz - wrz * wx,
        wry * wx,
        // column 13: I_zz
        wrz * wy,
        -wrz * wx,
        dwz - wrx * wy + wry * wx,
    ]
}

/// Y(V_r, V̇_r, ω, g) of docs/theory.md §1.4.
pub fn regressor(vr: &Twist, dvr: &Twist, omega: &Vector3<f64>, g: &Vector3<f64>) -> Regressor {
    let mut y = Regressor::zeros();
    let three = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let six = |v: &Twist| std::array::from_fn(|i| v[i]);
    let values = entries(&six(vr), &six(dvr), &three(omega), &three(g));
    for (&(r, c), v) in STRUCTURE.iter().zip(values) {
        y[(r, c)] = v;
    }
    y
}

/// Y θ and Yᵀ e, of a built regressor or of its entries as they are computed, over the entries
/// of [`regressor`] that are not identically zero, listed once column by column: each sum takes its
/// terms in the order a dense product does, so the numbers are the dense products', from 42
/// multiplications instead of 78. Written out with literal indices, the sums stay in registers
/// (a loop over a table of the indices ran the whole arm tick slower than the dense products).
macro_rules! over_structure {
    ($(($k:literal, $r:literal, $c:literal)),* $(,)?) => {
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

        /// (Y θ, Yᵀ e) of L bodies side by side, for each body's Y = [`regressor`]`(vr, dvr,
        /// omega, g)`, without building Y: each entry used where it is computed, each body's
        /// numbers [`regressor_times`]' and [`regressor_transpose_times`]' bit for bit: eq. (21)'s
        /// two uses of a body's Y per tick, without a 6 × 13 matrix zeroed, written and read back.
        /// Bodies side by side share vector instructions (SSE2 holds two).
        #[inline(always)]
        pub fn regressor_products<const L: usize>(
            vr: [&Twist; L],
            dvr: [&Twist; L],
            omega: [&Vector3<f64>; L],
            g: [&Vector3<f64>; L],
            theta: [&Parameters; L],
            e: [&Twist; L],
        ) -> [(Wrench, Parameters); L] {
            let y = entries(
                &std::array::from_fn(|i| Lanes::from_fn(|l| vr[l][i])),
                &std::array::from_fn(|i| Lanes::from_fn(|l| dvr[l][i])),
                &std::array::from_fn(|i| Lanes::from_fn(|l| omega[l][i])),
                &std::array::from_fn(|i| Lanes::from_fn(|l| g[l][i])),
            );
            let theta: [Lanes<L>; PARAMETERS] =
                std::array::from_fn(|c| Lanes::from_fn(|l| theta[l][c]));
            let e: [Lanes<L>; 6] = std::array::from_fn(|r| Lanes::from_fn(|l| e[l][r]));
            let mut f = [Lanes::<L>::ZERO; 6];
            $(f[$r] += y[$k] * theta[$c];)*
            let mut s = [Lanes::<L>::ZERO; PARAMETERS];
            $(s[$c] += y[$k] * e[$r];)*
            std::array::from_fn(|l| {
                (
                    Wrench::from_fn(|r, _| f[r].0[l]),
                    Parameters::from_fn(|c, _| s[c].0[l]),
                )
            })
        }
    };
}

over_structure!(
    (0, 0, 0),
    (1, 1, 0),
    (2, 2, 0),
    (3, 0, 1),
    (4, 1, 1),
    (5, 2, 1),
    (6, 4, 1),
    (7, 5, 1),
    (8, 0, 2),
    (9, 1, 2),
    (10, 2, 2),
    (11, 3, 2),
    (12, 5, 2),
    (13, 0, 3),
    (14, 1, 3),
    (15, 2, 3),
    (16, 3, 3),
    (17, 4, 3),
    (18, 4, 4),
    (19, 5, 4),
    (20, 3, 5),
    (21, 5, 5),
    (22, 3, 6),
    (23, 4, 6),
    (24, 3, 7),
    (25, 4, 7),
    (26, 5, 7),
    (27, 3, 8),
    (28, 4, 8),
    (29, 5, 8),
    (30, 3, 9),
    (31, 4, 9),
    (32, 5, 9),
    (33, 3, 10),
    (34, 4, 10),
    (35, 5, 10),
    (36, 3, 11),
    (37, 4, 11),
    (38, 5, 11),
    (39, 3, 12),
    (40, 4, 12),
    (41, 5, 12),
);
