//! Pressure-relief valves that protect each chamber.
//!
//! Above the cracking pressure the relief valve returns oil to tank. Its flow rises quadratically
//! over a blend band w and linearly with conductance g beyond it, so the flow is C¹ in pressure:
//! `Q = 0` for Δ ≤ 0, `g·Δ²/(2w)` for 0 < Δ < w, `g·(Δ − w/2)` for Δ ≥ w, with Δ = p − p_relief.

/// A chamber's relief valve to tank.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReliefValve {
    /// Cracking pressure p_relief (Pa, absolute).
    pub pressure: f64,
    /// Conductance g of the fully open relief valve (m³/(s·Pa)).
    pub conductance: f64,
    /// Width w of the band over which the valve opens (Pa).
    pub blend: f64,
}

impl ReliefValve {
    /// Flow (m³/s) out of a chamber at absolute pressure `p` into the tank.
    pub fn flow(&self, p: f64) -> f64 {
        let d = p - self.pressure;
        if d <= 0.0 {
            0.0
        } else if d < self.blend {
            self.conductance * d * d / (2.0 * self.blend)
        } else {
            self.conductance * (d - 0.5 * self.blend)
        }
    }
}
