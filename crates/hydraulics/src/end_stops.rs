//! End stops of the stroke: a stiff, one-sided spring–damper at both ends.
//!
//! Past an end, the stop pushes back with `k·δ + c·δ̇·min(δ/δ_c, 1)` (never pulling), where δ is the
//! penetration. Ramping the damping in over the first δ_c of penetration makes the force continuous
//! at contact, so a piston arriving at full speed sees no force jump.

/// End-stop parameters of an actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStops {
    /// Contact stiffness k (N/m, or N·m/rad).
    pub stiffness: f64,
    /// Contact damping c (N·s/m, or N·m·s/rad).
    pub damping: f64,
    /// Penetration δ_c over which the damping ramps in (m, or rad).
    pub damping_ramp: f64,
}

impl EndStops {
    /// Force (N, or N·m) on the piston at stroke `x` and rate `xdot`, for stops at 0 and `stroke`.
    pub fn force(&self, x: f64, xdot: f64, stroke: f64) -> f64 {
        let push = |depth: f64, rate: f64| {
            let ramp = (depth / self.damping_ramp).min(1.0);
            (self.stiffness * depth + self.damping * rate * ramp).max(0.0)
        };
        if x < 0.0 {
            push(-x, -xdot)
        } else if x > stroke {
            -push(x - stroke, xdot)
        } else {
            0.0
        }
    }
}
