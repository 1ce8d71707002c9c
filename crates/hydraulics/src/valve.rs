//! The proportional 4/3 directional valve: spool dynamics and the flows of its four metering edges.
//!
//! Signal chain (docs/theory.md §2.1, after the HIAB crane model's block `sbValve1SpoolDynamics`):
//! command u → saturation to ±1 → slew-rate limiter → second-order spool
//! `u_v/u = ω_n²/(s² + 2ζω_n s + ω_n²)`.
//!
//! The slew-rate limiter is a state r that follows the saturated command with
//! `ṙ = clamp((u − r)/τ_r, −R, R)`: a pure rate limit while the gap is large, and a first-order
//! approach with time constant τ_r ≪ 1/ω_n at the end, which keeps the state derivative bounded for
//! a fixed-step integrator.
//!
//! Edge flows (docs/theory.md §2.1; the HIAB crane model's block `liftValveFlows`), positive into
//! the chambers, u > 0 extends:
//! ```text
//! Q_a =  c_p1 ν(p_S − p_a) u S(u) + c_n1 ν(p_a − p_R) u S(−u) + g_p1 ν(p_S − p_a) − g_n1 ν(p_a − p_R)
//! Q_b = −c_n2 ν(p_b − p_R) u S(u) − c_p2 ν(p_S − p_b) u S(−u) + g_p2 ν(p_S − p_b) − g_n2 ν(p_b − p_R)
//! ```
//! The g terms are the optional null leakage of an underlapped spool, one orifice per edge that is
//! open whatever the spool position. The spool position used for metering is clamped to its travel
//! [−1, 1] (the state itself is not clipped; a ζ < 1 spool overshoots its command slightly).

use crate::orifice::nu;

/// Supply and return (tank) pressures of the power unit, absolute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supply {
    /// Supply pressure p_S (Pa).
    pub supply_pressure: f64,
    /// Return pressure p_R (Pa).
    pub return_pressure: f64,
}

/// One coefficient per metering edge: P→A, A→T, P→B, B→T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edges {
    /// Edge P→A (`c_p1`).
    pub p1: f64,
    /// Edge A→T (`c_n1`).
    pub n1: f64,
    /// Edge P→B (`c_p2`).
    pub p2: f64,
    /// Edge B→T (`c_n2`).
    pub n2: f64,
}

/// Constant description of a proportional valve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Valve {
    /// Flow coefficients of the fully open edges (m³/(s·√Pa)).
    pub flow: Edges,
    /// Null-leakage coefficients of each edge, open at any spool position (m³/(s·√Pa)).
    pub null_leakage: Edges,
    /// Spool natural frequency ω_n (rad/s).
    pub natural_frequency: f64,
    /// Spool damping ratio ζ.
    pub damping: f64,
    /// Slew-rate limit R of the spool reference (1/s).
    pub slew_rate: f64,
    /// Time constant τ_r of the slew-rate limiter's final approach (s).
    pub limiter_time_constant: f64,
    /// Transition pressure Δp_tr of the regularised square root (Pa).
    pub transition_pressure: f64,
}

/// Dynamic state of a valve spool (all normalised to the full opening).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpoolState {
    /// Spool position u_v.
    pub position: f64,
    /// Spool velocity u̇_v (1/s).
    pub velocity: f64,
    /// Output r of the slew-rate limiter, the spool's reference.
    pub reference: f64,
}

/// Flows through the valve's ports, positive into the chambers (m³/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortFlows {
    /// Flow into chamber A.
    pub a: f64,
    /// Flow into chamber B.
    pub b: f64,
}

impl SpoolState {
    /// The state from (position, velocity, reference), the first three entries of `a`.
    pub fn read(a: &[f64]) -> Self {
        Self {
            position: a[0],
            velocity: a[1],
            reference: a[2],
        }
    }

    /// Writes (position, velocity, reference) into `out`'s first three entries, the spool's part of
    /// [`crate::ActuatorState::to_array`]'s layout.
    pub fn write(&self, out: &mut [f64]) {
        out[..3].copy_from_slice(&[self.position, self.velocity, self.reference]);
    }
}

impl Valve {
    /// Time derivative of the spool state for a command `u` (saturated here to ±1).
    pub fn spool_rates(&self, s: &SpoolState, command: f64) -> SpoolState {
        let u = command.clamp(-1.0, 1.0);
        let w = self.natural_frequency;
        SpoolState {
            position: s.velocity,
            velocity: w * w * (s.reference - s.position) - 2.0 * self.damping * w * s.velocity,
            reference: ((u - s.reference) / self.limiter_time_constant)
                .clamp(-self.slew_rate, self.slew_rate),
        }
    }

    /// Flows into chambers A and B at spool position `spool` and chamber pressures `pa`, `pb`.
    pub fn port_flows(&self, supply: &Supply, spool: f64, pa: f64, pb: f64) -> PortFlows {
        let u = spool.clamp(-1.0, 1.0);
        let (up, un) = (u.max(0.0), u.min(0.0));
        let tr = self.transition_pressure;
        let (ps, pr) = (supply.supply_pressure, supply.return_pressure);
        let sa = nu(ps - pa, tr);
        let at = nu(pa - pr, tr);
        let sb = nu(ps - pb, tr);
        let bt = nu(pb - pr, tr);
        let (c, g) = (&self.flow, &self.null_leakage);
        PortFlows {
            a: c.p1 * sa * up + c.n1 * at * un + g.p1 * sa - g.n1 * at,
            b: -c.n2 * bt * up - c.p2 * sb * un + g.p2 * sb - g.n2 * bt,
        }
    }
}
