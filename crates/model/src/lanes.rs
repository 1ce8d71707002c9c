//! Numbers of L trees side by side, for one pass of a recursion over trees of one structure (the
//! two arms of a machine), or of L bodies side by side in one body's formula (eq. (21)'s regressor
//! products, [`crate::regressor::regressor_products`]).
//!
//! Every operation is IEEE's on each lane, so a lane's result is the one-tree code's bit for bit
//! when the operations come in the same order; laid side by side, a compiler issues one vector
//! instruction for the lanes where it issued one scalar instruction per tree.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// One number of each of L trees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lanes<const L: usize>(pub(crate) [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Zero in every lane.
    pub(crate) const ZERO: Self = Self([0.0; L]);

    /// The lanes `f(l)`.
    #[inline(always)]
    pub(crate) fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }
}

impl<const L: usize> Add for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] + o.0[l]))
    }
}

impl<const L: usize> AddAssign for Lanes<L> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const L: usize> Sub for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] - o.0[l]))
    }
}

impl<const L: usize> Mul for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] * o.0[l]))
    }
}

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|x| -x))
    }
}

/// A three-vector of lanes.
pub(crate) type Vec3<const L: usize> = [Lanes<L>; 3];

/// A spatial vector of lanes, [linear; angular] as [`crate::Twist`] and [`crate::Wrench`].
pub(crate) type Vec6<const L: usize> = [Lanes<L>; 6];

/// A 3 × 3 matrix of lanes, rows by columns.
pub(crate) type Mat3<const L: usize> = [[Lanes<L>; 3]; 3];

/// m x, in nalgebra's order of operations (column by column).
#[inline(always)]
pub(crate) fn mat_vec<const L: usize>(m: &Mat3<L>, x: &Vec3<L>) -> Vec3<L> {
    std::array::from_fn(|i| m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2])
}

/// a b, in nalgebra's order of operations (each column as [`mat_vec`]).
#[inline(always)]
pub(crate) fn mat_mul<const L: usize>(a: &Mat3<L>, b: &Mat3<L>) -> Mat3<L> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

/// a × b, in nalgebra's order of operations.
#[inline(always)]
pub(crate) fn cross<const L: usize>(a: &Vec3<L>, b: &Vec3<L>) -> Vec3<L> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// a + b.
#[inline(always)]
pub(crate) fn add<const L: usize, const K: usize>(
    a: &[Lanes<L>; K],
    b: &[Lanes<L>; K],
) -> [Lanes<L>; K] {
    std::array::from_fn(|k| a[k] + b[k])
}

/// a · b, summed from zero in order as nalgebra sums a six-vector's products.
#[inline(always)]
pub(crate) fn dot6<const L: usize>(a: &Vec6<L>, b: &Vec6<L>) -> Lanes<L> {
    let mut s = Lanes::ZERO;
    for k in 0..6 {
        s += a[k] * b[k];
    }
    s
}

/// The linear and angular halves of `v`.
#[inline(always)]
pub(crate) fn halves<const L: usize>(v: &Vec6<L>) -> (Vec3<L>, Vec3<L>) {
    ([v[0], v[1], v[2]], [v[3], v[4], v[5]])
}

/// `linear` and `angular` as one spatial vector.
#[inline(always)]
pub(crate) fn joined<const L: usize>(linear: &Vec3<L>, angular: &Vec3<L>) -> Vec6<L> {
    [
        linear[0], linear[1], linear[2], angular[0], angular[1], angular[2],
    ]
}

/// Entry k of each tree's six-vector `v(l)`, side by side.
#[inline(always)]
pub(crate) fn gather6<const L: usize>(v: impl Fn(usize) -> nalgebra::Vector6<f64>) -> Vec6<L> {
    let trees: [nalgebra::Vector6<f64>; L] = std::array::from_fn(v);
    std::array::from_fn(|k| Lanes::from_fn(|l| trees[l][k]))
}

/// Lane l of `v` as a six-vector.
#[inline(always)]
pub(crate) fn lane6<const L: usize>(v: &Vec6<L>, l: usize) -> nalgebra::Vector6<f64> {
    nalgebra::Vector6::from_fn(|k, _| v[k].0[l])
}
