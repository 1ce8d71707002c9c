//! VDC of a valve-controlled actuator (notes §2.2): the cylinder and valve regressors and the exact
//! inverse valve map. A vane actuator is the same with A_a = A_b = D and the angle as stroke (§2.3).
//!
//! With x the stroke, s_p its length, V_0 the dead volumes and ν the regularised root:
//! ```text
//! Y_d = [ ḟ_pr, ẋ/(V_0a/A_a + x), ẋ/(V_0b/A_b + s_p − x),
//!         (p_a − p_b)(A_a V_0b + A_b V_0a + A_a A_b s_p) / ((V_0a + A_a x)(V_0b + A_b(s_p − x))) ]
//! θ_d = [ 1/β, A_a, A_b, c_l ]
//! Y_v(u) = [ ν(p_S−p_a) S(u) u/h_a, ν(p_a−p_R) S(−u) u/h_a, ν(p_S−p_b) S(−u) u/h_b, ν(p_b−p_R) S(u) u/h_b ]
//! θ_v = [ c_p1, c_n1, c_p2, c_n2 ],   h_a = V_0a/A_a + x,  h_b = V_0b/A_b + s_p − x
//! ```
//! For the plant of the hydraulics crate (no relief flow, no cavitation, no null leakage),
//! Y_d(ḟ_p) θ_d = Y_v(u) θ_v exactly: A_a ṗ_a − A_b ṗ_b divided by β. The control law is
//! `u_fr = Y_d θ̂_d + k_x (ẋ_r − ẋ) + k_f (f_pr − f_p)` and the valve command the u with
//! Y_v(u) θ̂_v = u_fr, solved in closed form on either side of u = 0.

use dualarm_hydraulics::orifice::nu;
use nalgebra::SVector;

/// What the controller knows exactly of an actuator: its geometry and the supply pressures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorGeometry {
    /// Chamber A area (m², or displacement m³/rad).
    pub area_a: f64,
    /// Chamber B area (m², or m³/rad).
    pub area_b: f64,
    /// Stroke s_p (m, or rad).
    pub stroke: f64,
    /// Dead volume of chamber A (m³).
    pub dead_volume_a: f64,
    /// Dead volume of chamber B (m³).
    pub dead_volume_b: f64,
    /// Supply pressure p_S (Pa).
    pub supply_pressure: f64,
    /// Return pressure p_R (Pa).
    pub return_pressure: f64,
    /// Transition pressure of the regularised root ν (Pa).
    pub transition_pressure: f64,
}

/// The cylinder regressor's parameter vector θ_d = [1/β, A_a, A_b, c_l].
pub type CylinderParameters = SVector<f64, 4>;
/// The valve regressor's parameter vector θ_v = [c_p1, c_n1, c_p2, c_n2].
pub type ValveParameters = SVector<f64, 4>;

impl ActuatorGeometry {
    /// (h_a, h_b) = (V_0a/A_a + x, V_0b/A_b + s_p − x): chamber volumes per area.
    fn heights(&self, x: f64) -> (f64, f64) {
        (
            self.dead_volume_a / self.area_a + x,
            self.dead_volume_b / self.area_b + self.stroke - x,
        )
    }

    /// Y_d at stroke `x`, rate `xdot`, pressures `pa`, `pb`, and force rate `force_rate`.
    pub fn cylinder_regressor(
        &self,
        x: f64,
        xdot: f64,
        pa: f64,
        pb: f64,
        force_rate: f64,
    ) -> SVector<f64, 4> {
        let (ha, hb) = self.heights(x);
        let (aa, ab) = (self.area_a, self.area_b);
        let (v0a, v0b) = (self.dead_volume_a, self.dead_volume_b);
        let leak = (pa - pb) * (aa * v0b + ab * v0a + aa * ab * self.stroke)
            / ((v0a + aa * x) * (v0b + ab * (self.stroke - x)));
        SVector::<f64, 4>::new(force_rate, xdot / ha, xdot / hb, leak)
    }

    /// The four root terms ν(p_S−p_a)/h_a, ν(p_a−p_R)/h_a, ν(p_S−p_b)/h_b, ν(p_b−p_R)/h_b.
    fn roots(&self, x: f64, pa: f64, pb: f64) -> [f64; 4] {
        let (ha, hb) = self.heights(x);
        let tr = self.transition_pressure;
        let (ps, pr) = (self.supply_pressure, self.return_pressure);
        [
            nu(ps - pa, tr) / ha,
            nu(pa - pr, tr) / ha,
            nu(ps - pb, tr) / hb,
            nu(pb - pr, tr) / hb,
        ]
    }

    /// Y_v(u) at stroke `x` and pressures `pa`, `pb`.
    pub fn valve_regressor(&self, x: f64, pa: f64, pb: f64, u: f64) -> SVector<f64, 4> {
        let r = self.roots(x, pa, pb);
        let (up, un) = (u.max(0.0), u.min(0.0));
        SVector::<f64, 4>::new(r[0] * up, r[1] * un, r[2] * un, r[3] * up)
    }

    /// The valve command u with Y_v(u) θ̂_v = `u_fr` (before saturation). Each side's denominator
    /// is floored at `floor` (a fraction of its value at full pressure drops) so that a chamber at
    /// supply or tank pressure cannot ask for an unbounded opening.
    pub fn inverse_valve_map(
        &self,
        x: f64,
        pa: f64,
        pb: f64,
        u_fr: f64,
        valve: &ValveParameters,
    ) -> f64 {
        let r = self.roots(x, pa, pb);
        let (ha, hb) = self.heights(x);
        let full = (self.supply_pressure - self.return_pressure).sqrt();
        let floor = 1e-3 * full * (valve.max() / ha.min(hb));
        if u_fr >= 0.0 {
            u_fr / (valve[0] * r[0] + valve[3] * r[3]).max(floor)
        } else {
            u_fr / (valve[1] * r[1] + valve[2] * r[2]).max(floor)
        }
    }
}
