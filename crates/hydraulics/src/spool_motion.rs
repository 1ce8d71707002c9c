//! The valve's slew limiter and spool integrated exactly over one step of a held command.
//!
//! Under a command u held over the step, the limiter and the spool of [`Valve::spool_rates`] are a
//! linear system in each of the limiter's two regimes, with the state z = (u_v, u̇_v, r, w):
//! ```text
//! following (|u − r| ≤ R τ_r):  ṙ = (w − r)/τ_r,  w = u
//! clamped   (|u − r| > R τ_r):  ṙ = w,            w = R sign(u − r)
//! spool, both:                  ü_v = ω_n² (r − u_v) − 2ζω_n u̇_v,   ẇ = 0
//! ```
//! so each regime advances z by a matrix exponential. A clamped limiter closes the gap at the rate
//! R, reaching the band |u − r| = R τ_r after t* = (|u − r| − R τ_r)/R, where its rate meets the
//! following regime's without a jump; it follows from then on, since a held command's gap only
//! shrinks. RK4 instead resolves the limiter's final approach poorly at the 1 ms step (τ_r = 0.5 ms:
//! its stability function gives 1/3 per step for the exact e⁻²) and smooths over the regime's
//! switch; here both are exact, and the pressures' stages see the spool where it is.

use crate::valve::{SpoolState, Valve};
use nalgebra::{Matrix4, Vector4};

/// The regime matrices of one valve, and their exponentials over half a step and a whole one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpoolMotion {
    /// What they were computed for: ω_n, ζ, R, τ_r and the step h (NaN: nothing yet).
    key: [f64; 5],
    following: Matrix4<f64>,
    clamped: Matrix4<f64>,
    /// exp(A h/2) and exp(A h) of each regime.
    following_exp: [Matrix4<f64>; 2],
    clamped_exp: [Matrix4<f64>; 2],
}

impl Default for SpoolMotion {
    /// Fits no valve: the first [`SpoolMotion::refit`] computes it.
    fn default() -> Self {
        Self {
            key: [f64::NAN; 5],
            following: Matrix4::zeros(),
            clamped: Matrix4::zeros(),
            following_exp: [Matrix4::zeros(); 2],
            clamped_exp: [Matrix4::zeros(); 2],
        }
    }
}

/// The valve's parameters the spool's motion depends on, and the step.
fn key(valve: &Valve, h: f64) -> [f64; 5] {
    [
        valve.natural_frequency,
        valve.damping,
        valve.slew_rate,
        valve.limiter_time_constant,
        h,
    ]
}

impl SpoolMotion {
    /// The motion of `valve`'s spool over steps of `h` seconds.
    pub fn new(valve: &Valve, h: f64) -> Self {
        let (w, z, tau) = (
            valve.natural_frequency,
            valve.damping,
            valve.limiter_time_constant,
        );
        let spool = |limiter: [f64; 4]| {
            Matrix4::from_row_slice(&[
                0.0,
                1.0,
                0.0,
                0.0,
                -w * w,
                -2.0 * z * w,
                w * w,
                0.0,
                limiter[0],
                limiter[1],
                limiter[2],
                limiter[3],
                0.0,
                0.0,
                0.0,
                0.0,
            ])
        };
        let following = spool([0.0, 0.0, -1.0 / tau, 1.0 / tau]);
        let clamped = spool([0.0, 0.0, 0.0, 1.0]);
        let exps = |a: &Matrix4<f64>| [(a * (0.5 * h)).exp(), (a * h).exp()];
        Self {
            key: key(valve, h),
            following,
            clamped,
            following_exp: exps(&following),
            clamped_exp: exps(&clamped),
        }
    }

    /// Recomputes the exponentials when `valve` or the step `h` are not the ones they were
    /// computed for (a new step size, a changed parameter); a plant keeps one per valve.
    pub fn refit(&mut self, valve: &Valve, h: f64) {
        if self.key != key(valve, h) {
            *self = Self::new(valve, h);
        }
    }

    /// The spool's states half a step and a whole step after `s` under `command` (saturated to
    /// ±1 as [`Valve::spool_rates`] does), exactly.
    pub fn path(&self, s: &SpoolState, command: f64) -> SpoolPath {
        let u = command.clamp(-1.0, 1.0);
        let [_, _, rate, tau, step] = self.key;
        let gap = u - s.reference;
        let z0 = |w: f64| Vector4::new(s.position, s.velocity, s.reference, w);
        let at = |z: Vector4<f64>| SpoolState {
            position: z[0],
            velocity: z[1],
            reference: z[2],
        };
        let band = rate * tau;
        let both = |e: &[Matrix4<f64>; 2], z: Vector4<f64>| SpoolPath {
            middle: at(e[0] * z),
            end: at(e[1] * z),
        };
        // A NaN gap (a NaN command or reference) takes this branch too: its states come out NaN,
        // for the plant's finiteness check, where the switch's exponentials would not be defined.
        if gap.abs() <= band || gap.is_nan() {
            return both(&self.following_exp, z0(u));
        }
        let z = z0(rate * gap.signum());
        let switch = (gap.abs() - band) / rate;
        if switch >= step {
            return both(&self.clamped_exp, z);
        }
        // The limiter reaches the band within the step: clamped until then, following after.
        let mut reached = (self.clamped * switch).exp() * z;
        reached[3] = u;
        let half = 0.5 * step;
        if switch >= half {
            SpoolPath {
                middle: at(self.clamped_exp[0] * z),
                end: at((self.following * (step - switch)).exp() * reached),
            }
        } else {
            let middle = (self.following * (half - switch)).exp() * reached;
            SpoolPath {
                middle: at(middle),
                end: at(self.following_exp[0] * middle),
            }
        }
    }
}

/// The spool's states in the middle and at the end of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpoolPath {
    /// Half a step in.
    pub middle: SpoolState,
    /// At the step's end.
    pub end: SpoolState,
}

impl SpoolPath {
    /// The state at the fraction `s` of the step where an RK4 stage point lies (½ or 1).
    pub fn at(&self, s: f64) -> &SpoolState {
        if s < 1.0 { &self.middle } else { &self.end }
    }
}
