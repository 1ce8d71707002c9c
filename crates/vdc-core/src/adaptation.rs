//! Projection-based parameter adaptation (docs/theory.md §1.5).
//!
//! Per parameter γ, with s_γ the adaptation signal (for a rigid body s = Yᵀ (V_r − V)):
//! ```text
//! dθ̂_γ/dt = P(s_γ, ρ_γ, θ⁻_γ, θ⁺_γ, θ̂_γ) = 0     if θ̂_γ ≤ θ⁻_γ and s_γ ≤ 0
//!                                        = 0     if θ̂_γ ≥ θ⁺_γ and s_γ ≥ 0
//!                                        = ρ_γ s_γ otherwise
//! ```
//! For θ⁻ ≤ θ ≤ θ⁺ this gives (θ_γ − θ̂_γ)(s_γ − P_γ/ρ_γ) ≤ 0, which removes the adaptation terms
//! from the Lyapunov derivative. Its discrete form is the limited integrator
//! θ̂ ← clip(θ̂ + Δt ρ s, θ⁻, θ⁺), as in the HIAB crane model (docs/model.md).

use nalgebra::SVector;

/// The projection function P of docs/theory.md §1.5 for one parameter.
pub fn projection(s: f64, rho: f64, lower: f64, upper: f64, estimate: f64) -> f64 {
    if (estimate <= lower && s <= 0.0) || (estimate >= upper && s >= 0.0) {
        0.0
    } else {
        rho * s
    }
}

/// Gains and bounds of one adapted parameter vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptation<const N: usize> {
    /// Adaptation gains ρ (one per parameter, ≥ 0; 0 freezes it).
    pub gain: SVector<f64, N>,
    /// Lower bounds θ⁻.
    pub lower: SVector<f64, N>,
    /// Upper bounds θ⁺.
    pub upper: SVector<f64, N>,
}

impl<const N: usize> Adaptation<N> {
    /// Bounds `nominal × [low, high]` around a nominal vector (swapped where the nominal is
    /// negative, so that the lower bound stays below), with gains `gain`.
    pub fn around(nominal: &SVector<f64, N>, low: f64, high: f64, gain: SVector<f64, N>) -> Self {
        let a = nominal * low;
        let b = nominal * high;
        Self {
            gain,
            lower: a.zip_map(&b, f64::min),
            upper: a.zip_map(&b, f64::max),
        }
    }

    /// One step of length `dt` of the limited integrator: θ̂ ← clip(θ̂ + dt ρ s, θ⁻, θ⁺). The clip
    /// alone is [`projection`]'s step: where P is zero (on a bound, pushed outwards) the unprojected
    /// step ends beyond that bound and the clip returns it to the bound, which is where a zero step
    /// clipped ends too; elsewhere both are dt ρ s. So no parameter needs P's tests. (Two
    /// differences: a zero estimate held on a zero bound may come out as −0.0, and a frozen
    /// parameter, ρ = 0, on a bound turns an infinite signal into NaN where P gave 0.)
    ///
    /// The clip is written out rather than `f64::clamp`, whose check that the bounds are ordered
    /// cost a third of the step; its results are clamp's wherever θ⁻ ≤ θ⁺, which every controller's
    /// bounds are ([`Adaptation::around`], and the nominal ones from the scenario's validated
    /// bounds). Unordered bounds would give θ⁺ where clamp panicked.
    pub fn update(&self, estimate: &mut SVector<f64, N>, s: &SVector<f64, N>, dt: f64) {
        for k in 0..N {
            let x = estimate[k] + dt * (self.gain[k] * s[k]);
            let x = if x < self.lower[k] { self.lower[k] } else { x };
            estimate[k] = if x > self.upper[k] { self.upper[k] } else { x };
        }
    }

    /// How many estimates sit on a bound.
    pub fn on_bounds(&self, estimate: &SVector<f64, N>) -> usize {
        (0..N)
            .filter(|&k| estimate[k] <= self.lower[k] || estimate[k] >= self.upper[k])
            .count()
    }
}
