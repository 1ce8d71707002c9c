//! Discrete filters of measured signals (docs/theory.md §1.6 and §6): the controller differentiates encoders
//! and strokes itself.
//!
//! A second-order low-pass `ω_c²/(s² + 2ζω_c s + ω_c²)` and its filtered derivative
//! `s ω_c²/(s² + 2ζω_c s + ω_c²)`, both discretised by Tustin (s = (2/T)(z − 1)/(z + 1)) as in the
//! HIAB crane model (docs/model.md), and a first-order low-pass `dy/dt = c (x − y)` discretised
//! exactly for a held input (the paper's eqs. 18–19). Each filter starts at its first input: in
//! steady state, so a start causes no transient.

use nalgebra::SVector;
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub};

/// A biquad in transposed direct form II.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
    started: bool,
}

impl Biquad {
    fn tustin(cutoff_hz: f64, damping: f64, dt: f64, derivative: bool) -> Self {
        let w = 2.0 * PI * cutoff_hz;
        let k = 2.0 / dt;
        let a0 = k * k + 2.0 * damping * w * k + w * w;
        let b = if derivative {
            [k * w * w / a0, 0.0, -k * w * w / a0]
        } else {
            [w * w / a0, 2.0 * w * w / a0, w * w / a0]
        };
        Self {
            b,
            a: [
                (2.0 * w * w - 2.0 * k * k) / a0,
                (k * k - 2.0 * damping * w * k + w * w) / a0,
            ],
            z: [0.0; 2],
            started: false,
        }
    }

    /// Second-order low-pass with cut-off `cutoff_hz`, damping ratio `damping`, sample time `dt`.
    pub fn low_pass(cutoff_hz: f64, damping: f64, dt: f64) -> Self {
        Self::tustin(cutoff_hz, damping, dt, false)
    }

    /// The low-pass's filtered derivative: the rate of the signal, low-passed.
    pub fn derivative(cutoff_hz: f64, damping: f64, dt: f64) -> Self {
        Self::tustin(cutoff_hz, damping, dt, true)
    }

    /// Filters the next sample.
    pub fn step(&mut self, x: f64) -> f64 {
        advance(&self.b, &self.a, &mut self.z, &mut self.started, x)
    }

    /// The transposed direct form's two delays: with the input, all the filter remembers (a
    /// snapshot's entries; writing them sets the filter's memory).
    pub fn state_mut(&mut self) -> &mut [f64; 2] {
        &mut self.z
    }

    /// Whether it has taken its first input (before, the next input starts it in steady
    /// state): with the delays, what a saved run's filter must get back.
    pub fn started_mut(&mut self) -> &mut bool {
        &mut self.started
    }

    /// A new, unstarted bank of `N` channels with this filter's coefficients.
    pub fn bank<const N: usize>(&self) -> BiquadBank<N> {
        BiquadBank {
            b: self.b,
            a: self.a,
            z: [SVector::zeros(); 2],
            started: false,
        }
    }
}

/// One biquad's coefficients over `N` channels that are sampled together (a twist's six
/// components): the same arithmetic per channel as `N` [`Biquad`]s, in vector operations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiquadBank<const N: usize> {
    b: [f64; 3],
    a: [f64; 2],
    z: [SVector<f64, N>; 2],
    started: bool,
}

impl<const N: usize> BiquadBank<N> {
    /// Filters the next sample of every channel.
    pub fn step(&mut self, x: &SVector<f64, N>) -> SVector<f64, N> {
        advance(&self.b, &self.a, &mut self.z, &mut self.started, *x)
    }

    /// Every channel's two delays ([`Biquad::state_mut`]).
    pub fn state_mut(&mut self) -> &mut [SVector<f64, N>; 2] {
        &mut self.z
    }

    /// Whether the bank has taken its first input ([`Biquad::started_mut`]).
    pub fn started_mut(&mut self) -> &mut bool {
        &mut self.started
    }
}

/// One step of the transposed direct form II with coefficients `b`, `a` on the state `z`, for a
/// single channel or a vector of them alike; a filter not yet `started` starts in steady state at
/// `x`, where its output is the DC gain (1 or 0) times x.
fn advance<T>(b: &[f64; 3], a: &[f64; 2], z: &mut [T; 2], started: &mut bool, x: T) -> T
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T> + Div<f64, Output = T>,
{
    if !*started {
        let y = x * (b[0] + b[1] + b[2]) / (1.0 + a[0] + a[1]);
        z[1] = x * b[2] - y * a[1];
        z[0] = y - x * b[0];
        *started = true;
    }
    let y = x * b[0] + z[0];
    z[0] = x * b[1] - y * a[0] + z[1];
    z[1] = x * b[2] - y * a[1];
    y
}

/// First-order low-pass dy/dt = c (x − y), exact for an input held over each sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrder {
    alpha: f64,
    y: f64,
    started: bool,
}

impl FirstOrder {
    /// A filter of rate `c` (1/s) sampled every `dt`.
    pub fn new(c: f64, dt: f64) -> Self {
        Self {
            alpha: 1.0 - (-c * dt).exp(),
            y: 0.0,
            started: false,
        }
    }

    /// Multiplies what it remembers by `k`: the filter of k x from a start of k x.
    pub fn scale(&mut self, k: f64) {
        self.y *= k;
    }

    /// Its output and whether it has started: all it remembers (a snapshot's entries).
    pub fn state_mut(&mut self) -> (&mut f64, &mut bool) {
        (&mut self.y, &mut self.started)
    }

    /// Filters the next sample; the first sample sets the state.
    pub fn step(&mut self, x: f64) -> f64 {
        if self.started {
            self.y += self.alpha * (x - self.y);
        } else {
            self.y = x;
            self.started = true;
        }
        self.y
    }
}
