//! The two oil chambers of a double-acting actuator: volumes, pressure dynamics, pressure force.
//!
//! Chamber A is the piston side, x ∈ [0, s_p] the stroke (docs/theory.md §2.1; the HIAB crane
//! model's blocks `sbChamberAPressure`, `sbChamberBPressure`, `sbLeakageFlow`), with the cavitation
//! and relief limits inside the balance:
//! ```text
//! ṗ_a = β_eff(p_a) (Q_a − A_a ẋ − Q_L − Q_ra) / (V_0a + A_a x)
//! ṗ_b = β_eff(p_b) (Q_b + A_b ẋ + Q_L − Q_rb) / (V_0b + A_b (s_p − x))
//! Q_L = c_l (p_a − p_b),   f_p = A_a p_a − A_b p_b
//! ```
//! A vane-type rotary actuator is the same with A_a = A_b = D (m³/rad), x the angle (docs/theory.md §2.3).

use crate::fluid::Fluid;
use crate::relief::ReliefValve;

/// Constant description of the chambers of a cylinder or rotary actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chambers {
    /// Effective area of chamber A (m², or m³/rad for a rotary actuator).
    pub area_a: f64,
    /// Effective area of chamber B (m², or m³/rad).
    pub area_b: f64,
    /// Stroke s_p between the end stops (m, or rad).
    pub stroke: f64,
    /// Dead (hose and port) volume of chamber A at x = 0 (m³).
    pub dead_volume_a: f64,
    /// Dead volume of chamber B at x = s_p (m³).
    pub dead_volume_b: f64,
    /// Internal (cross-piston) leakage coefficient c_l (m³/(s·Pa)).
    pub leakage: f64,
    /// Oil properties.
    pub fluid: Fluid,
    /// Relief valve of each chamber.
    pub relief: ReliefValve,
}

/// Every flow in the chambers' volume balance (m³/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChamberFlows {
    /// Valve flow into chamber A.
    pub valve_a: f64,
    /// Valve flow into chamber B.
    pub valve_b: f64,
    /// Internal leakage from A to B.
    pub leakage: f64,
    /// Relief flow out of chamber A.
    pub relief_a: f64,
    /// Relief flow out of chamber B.
    pub relief_b: f64,
}

impl Chambers {
    /// Oil volumes (V_a, V_b) at stroke `x` (m³).
    ///
    /// An end stop lets the piston penetrate a little past the stroke; the dead volumes keep both
    /// volumes positive there (they are hundreds of millimetres of stroke), so no guard is needed.
    pub fn volumes(&self, x: f64) -> (f64, f64) {
        (
            self.dead_volume_a + self.area_a * x,
            self.dead_volume_b + self.area_b * (self.stroke - x),
        )
    }

    /// Pressure-induced force `f_p = A_a p_a − A_b p_b` (N, or N·m).
    pub fn pressure_force(&self, pa: f64, pb: f64) -> f64 {
        self.area_a * pa - self.area_b * pb
    }

    /// Pressure rates (ṗ_a, ṗ_b) and the flows that produce them, for valve port flows
    /// `(qa, qb)` at stroke `x` and rate `xdot`.
    pub fn pressure_rates(
        &self,
        pa: f64,
        pb: f64,
        x: f64,
        xdot: f64,
        qa: f64,
        qb: f64,
    ) -> (f64, f64, ChamberFlows) {
        let (va, vb) = self.volumes(x);
        let flows = ChamberFlows {
            valve_a: qa,
            valve_b: qb,
            leakage: self.leakage * (pa - pb),
            relief_a: self.relief.flow(pa),
            relief_b: self.relief.flow(pb),
        };
        let dpa = self.fluid.effective_bulk_modulus(pa)
            * (qa - self.area_a * xdot - flows.leakage - flows.relief_a)
            / va;
        let dpb = self.fluid.effective_bulk_modulus(pb)
            * (qb + self.area_b * xdot + flows.leakage - flows.relief_b)
            / vb;
        (dpa, dpb, flows)
    }

    /// Oil-column stiffness `k_h = β_eff(p_a) A_a²/V_a + β_eff(p_b) A_b²/V_b` at stroke `x`
    /// (N/m, or N·m/rad): the spring the locked chambers make.
    pub fn hydraulic_stiffness(&self, pa: f64, pb: f64, x: f64) -> f64 {
        let (va, vb) = self.volumes(x);
        self.fluid.effective_bulk_modulus(pa) * self.area_a.powi(2) / va
            + self.fluid.effective_bulk_modulus(pb) * self.area_b.powi(2) / vb
    }

    /// Chamber pressures (p_a, p_b) that make the pressure force equal `force`, with the chamber
    /// that works against the load (B for force ≥ 0, A otherwise) held at `low_side_pressure`.
    pub fn equilibrium_pressures(&self, force: f64, low_side_pressure: f64) -> (f64, f64) {
        if force >= 0.0 {
            (
                (force + self.area_b * low_side_pressure) / self.area_a,
                low_side_pressure,
            )
        } else {
            (
                low_side_pressure,
                (self.area_a * low_side_pressure - force) / self.area_b,
            )
        }
    }
}
