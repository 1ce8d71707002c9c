//! The oil's effective bulk modulus, with its drop at low pressure (cavitation).
//!
//! Pressures throughout the crate are absolute. Near vapour pressure, released air and vapour make
//! the oil far more compliant; modelling that as a drop of the effective bulk modulus keeps the
//! pressure state positive without clipping it: the chamber balance `ṗ = β_eff(p)·(ΣQ − V̇)/V`
//! slows down as p → 0 instead of crossing zero.
//!
//! With r = p/p_cav and a floor ratio ε:
//! - r ≥ 1: β_eff = β;
//! - 0 ≤ r < 1: β_eff = β·(ε + (1 − ε)·r·(2 − r)), which meets β with zero slope at r = 1;
//! - r < 0 (reached only by an integration step overshooting): β_eff = β·ε·exp(2(1 − ε)r/ε), the
//!   C¹ continuation, positive, so that inflow still raises the pressure and outflow barely lowers it.

/// Fluid properties of one hydraulic circuit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Bulk modulus β of the oil and hoses (Pa).
    pub bulk_modulus: f64,
    /// Absolute pressure p_cav below which the effective bulk modulus drops (Pa).
    pub cavitation_pressure: f64,
    /// Ratio ε = β_eff(0)/β of the fully cavitated oil (dimensionless, in (0, 1]).
    pub bulk_modulus_floor: f64,
}

impl Fluid {
    /// Effective bulk modulus β_eff(p) at absolute pressure `p` (Pa).
    pub fn effective_bulk_modulus(&self, p: f64) -> f64 {
        let r = p / self.cavitation_pressure;
        let eps = self.bulk_modulus_floor;
        let shape = if r >= 1.0 {
            1.0
        } else if r >= 0.0 {
            eps + (1.0 - eps) * r * (2.0 - r)
        } else {
            eps * (2.0 * (1.0 - eps) * r / eps).exp()
        };
        self.bulk_modulus * shape
    }
}
