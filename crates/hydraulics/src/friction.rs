//! Actuator friction in the linear-in-parameters form of Zhu & Piedboeuf (docs/theory.md §2.1).
//!
//! The friction force is `f_f = Y_f θ_f`, with the same regressor in the plant and in the
//! controller (which adapts θ_f), so the two share one definition of the friction family:
//! ```text
//! ż = v − |v| z / z_ss                      bristle deflection
//! ṽ̇ = a (|v| − ṽ)                           low-pass of |v|, a = 10 s⁻¹ in the HIAB crane model
//! L = 1 / (1 + (δ_1 ṽ)³)                    ≈ 1 at rest, → 0 when sliding
//! g(z) = clamp(z/z_ss, 0, 1),  φ_f(f) = f/(1 + δ|f|)
//! Y_f = [ (1−L) g(z) S(z), −(1−L) g(−z) S(−z), (1−L), (1−L) S(v) φ_v v, (1−L) S(−v) φ_v v,
//!         S(f_p) L φ_f(f_p), S(−f_p) L φ_f(f_p) ]
//! θ_f = [ F_C+, F_C−, k_0, b+, b−, F_S+, F_S− ]
//! ```
//! with v the actuator rate and f_p the pressure-induced force. The net force the actuator
//! delivers is `f_p − f_f`. S(·) is the unit step (1 for a positive argument, else 0).

/// Number of friction parameters θ_f.
pub const FRICTION_PARAMETERS: usize = 7;

/// The seven linear friction parameters θ_f (N, N·s/m; N·m and N·m·s/rad for a rotary actuator).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionCoefficients {
    /// Coulomb level for positive bristle deflection, F_C+.
    pub coulomb_pos: f64,
    /// Coulomb level for negative bristle deflection, F_C−.
    pub coulomb_neg: f64,
    /// Offset k_0 while sliding.
    pub offset: f64,
    /// Viscous coefficient for positive rates, b+.
    pub viscous_pos: f64,
    /// Viscous coefficient for negative rates, b−.
    pub viscous_neg: f64,
    /// Static level for a positive pressure force, F_S+.
    pub static_pos: f64,
    /// Static level for a negative pressure force, F_S−.
    pub static_neg: f64,
}

impl FrictionCoefficients {
    /// θ_f in the regressor's order.
    pub fn to_array(&self) -> [f64; FRICTION_PARAMETERS] {
        [
            self.coulomb_pos,
            self.coulomb_neg,
            self.offset,
            self.viscous_pos,
            self.viscous_neg,
            self.static_pos,
            self.static_neg,
        ]
    }
}

/// The shape constants of the friction model, not adapted by the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionShape {
    /// Steady-state bristle deflection z_ss (m, or rad).
    pub bristle_saturation: f64,
    /// Switching constant δ_1 (s/m, or s/rad).
    pub switching: f64,
    /// Viscous shape factor φ_v.
    pub viscous_gain: f64,
    /// Static shape constant δ of φ_f (1/N, or 1/(N·m)).
    pub static_gain: f64,
    /// Rate a of the low-pass filter of |v| (1/s).
    pub speed_filter_rate: f64,
}

/// Friction model: coefficients and shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// The linear parameters θ_f.
    pub coefficients: FrictionCoefficients,
    /// The shape constants.
    pub shape: FrictionShape,
}

/// Internal states of the friction model.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrictionState {
    /// Bristle deflection z (m, or rad).
    pub bristle: f64,
    /// Low-passed speed ṽ (m/s, or rad/s).
    pub speed: f64,
}

fn step(x: f64) -> f64 {
    if x > 0.0 { 1.0 } else { 0.0 }
}

impl FrictionShape {
    /// Friction regressor Y_f at rate `v` and pressure force `f_p`, for the state `s`.
    pub fn regressor(&self, s: &FrictionState, v: f64, f_p: f64) -> [f64; FRICTION_PARAMETERS] {
        let z = s.bristle;
        let l = 1.0 / (1.0 + (self.switching * s.speed).powi(3));
        let slide = 1.0 - l;
        let g = |z: f64| (z / self.bristle_saturation).clamp(0.0, 1.0);
        let phi_f = f_p / (1.0 + self.static_gain * f_p.abs());
        [
            slide * g(z) * step(z),
            -slide * g(-z) * step(-z),
            slide,
            slide * step(v) * self.viscous_gain * v,
            slide * step(-v) * self.viscous_gain * v,
            step(f_p) * l * phi_f,
            step(-f_p) * l * phi_f,
        ]
    }

    /// Time derivative of the friction state at rate `v`.
    pub fn state_rates(&self, s: &FrictionState, v: f64) -> FrictionState {
        FrictionState {
            bristle: v - v.abs() * s.bristle / self.bristle_saturation,
            speed: self.speed_filter_rate * (v.abs() - s.speed),
        }
    }
}

impl Friction {
    /// Friction force `f_f = Y_f θ_f` (opposes motion; the actuator delivers f_p − f_f).
    pub fn force(&self, s: &FrictionState, v: f64, f_p: f64) -> f64 {
        let y = self.shape.regressor(s, v, f_p);
        let theta = self.coefficients.to_array();
        y.iter().zip(theta.iter()).map(|(a, b)| a * b).sum()
    }
}
