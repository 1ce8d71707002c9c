//! The sine and cosine of a joint angle, the one transcendental function of the arms' position
//! work (every link and every cylinder triangle turns by one).
//!
//! [`sin_cos`] reduces the angle by multiples of π/2 against a three-part π/2 (Cody and Waite:
//! the first two parts' products with the multiple are exact) and evaluates the minimax
//! polynomials of Sun's fdlibm (`k_sin.c`, `k_cos.c`, as FreeBSD's msun keeps them) on the
//! remainder with its rounding tail: within one unit in the last place of the exact values. The
//! plant evaluates 42 of them per 1 ms period and each controller tick 28, where libm's general
//! `sincos` took about 30 instructions more each (a vector form over an arm's seven angles, tried,
//! ran slower on SSE2). Angles beyond `REDUCED` (400 rad, far outside any joint's range) and non-finite ones
//! go to the standard library.
//!
//! The polynomials' coefficients and the reduction's constants are fdlibm's, under its notice:
//! Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved. Developed at SunPro, a Sun
//! Microsystems, Inc. business. Permission to use, copy, modify, and distribute this software is
//! freely granted, provided that this notice is preserved.

/// The largest |angle| (rad) reduced here, 254 multiples of π/2. The multiple's products with the
/// first two parts of π/2 (31 and 32 bits) are exact far beyond, but the reduction's error, about
/// n 2⁻¹²¹, must stay below an ulp of the smallest remainder a double leaves near n π/2; fdlibm
/// takes a third part for that where the remainder cancels more than 49 bits. Up to here the test
/// checks the doubles next to every multiple, where the remainder is smallest.
const REDUCED: f64 = 400.0;

// π/2 = PIO2_1 + PIO2_2 + PIO2_2T to about 118 bits.
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_2T: f64 = 2.0222662487959506e-21;
/// 1.5 × 2⁵²: adding and subtracting it rounds to the nearest integer, ties to even.
const ROUND: f64 = 6755399441055744.0;

const S1: f64 = -0.16666666666666632;
const S2: f64 = 0.00833333333332249;
const S3: f64 = -0.0001984126982985795;
const S4: f64 = 2.7557313707070068e-06;
const S5: f64 = -2.5050760253406863e-08;
const S6: f64 = 1.58969099521155e-10;

const C1: f64 = 0.0416666666666666;
const C2: f64 = -0.001388888888887411;
const C3: f64 = 2.480158728947673e-05;
const C4: f64 = -2.7557314351390663e-07;
const C5: f64 = 2.087572321298175e-09;
const C6: f64 = -1.1359647557788195e-11;

/// (sin x, cos x), each within one unit in the last place.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // One comparison, negated, sends the infinities and NaN to the standard library too (an
    // `is_finite` test beside it cost the plant period 200 instructions).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(x.abs() <= REDUCED) {
        return x.sin_cos();
    }
    let n = (x * std::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    // x − n π/2 as the pair (r, tail), r + tail to about 2⁻¹⁰⁰ relative.
    let t = x - n * PIO2_1;
    let w = n * PIO2_2;
    let r0 = t - w;
    let w = n * PIO2_2T - ((t - r0) - w);
    let r = r0 - w;
    let tail = (r0 - r) - w;
    let z = r * r;
    let v = z * r;
    let ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    let s = r - ((z * (0.5 * tail - v * ps) - tail) - v * S1);
    let pc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + (z * pc - r * tail));
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}
