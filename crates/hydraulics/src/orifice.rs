//! Turbulent orifice flow through one metering edge of a valve.
//!
//! The square-root law `Q = c · u · ν(Δp)` (docs/theory.md §2.1, after Zhu & Piedboeuf 2004 and
//! Lampinen, Koivumäki & Mattila 2019) has an infinite derivative at Δp = 0, which a closing
//! valve or a balanced chamber reaches. Below a transition pressure Δp_tr the root is replaced by a
//! cubic that matches its value and slope at ±Δp_tr, so ν is C¹ everywhere and finite in slope.

/// Default transition pressure Δp_tr of the regularised root: 0.5 bar.
///
/// Small against the working pressure drops (tens of bar), large enough that the slope
/// 5/(4√Δp_tr) at Δp = 0 stays moderate for a fixed-step integrator.
pub const DEFAULT_TRANSITION_PRESSURE: f64 = 0.5e5;

/// Regularised signed square root ν(Δp) in √Pa.
///
/// `ν = sign(Δp)·√|Δp|` for |Δp| ≥ Δp_tr, and `ν = (Δp/√Δp_tr)·(5/4 − ¼(Δp/Δp_tr)²)` below it.
pub fn nu(dp: f64, transition_pressure: f64) -> f64 {
    if dp.abs() >= transition_pressure {
        dp.signum() * dp.abs().sqrt()
    } else {
        let r = dp / transition_pressure;
        dp / transition_pressure.sqrt() * (1.25 - 0.25 * r * r)
    }
}

/// Derivative dν/dΔp of [`nu`], continuous at ±Δp_tr.
pub fn nu_derivative(dp: f64, transition_pressure: f64) -> f64 {
    if dp.abs() >= transition_pressure {
        0.5 / dp.abs().sqrt()
    } else {
        let r = dp / transition_pressure;
        (1.25 - 0.75 * r * r) / transition_pressure.sqrt()
    }
}

/// Flow coefficient `c = Q_N / √Δp_N` of a fully open edge (m³/(s·√Pa)), from a valve's
/// nominal flow `Q_N` (m³/s) at its nominal pressure drop per edge `Δp_N` (Pa).
pub fn flow_coefficient(nominal_flow: f64, nominal_pressure_drop: f64) -> f64 {
    nominal_flow / nominal_pressure_drop.sqrt()
}
