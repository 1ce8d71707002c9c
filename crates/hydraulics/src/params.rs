//! User-facing actuator parameters, in datasheet terms, with defaults and their sources.
//!
//! Each parameter set is flat (one name per number) so that Python keyword arguments, scenario
//! files and error messages all use the same names; [`CylinderParams::actuator`] and
//! [`RotaryParams::actuator`] derive the model (areas, flow coefficients, ...) from them.
//!
//! Sources: "HIAB crane" marks the value of the HIAB XS 031 heavy-duty lab crane in the HIAB crane
//! model, the public MATLAB/Simulink VDC model of G. Petrović & J. Mattila (docs/model.md,
//! docs/theory.md §2.4). "Design" marks a value chosen here, with its rationale.

use crate::actuator::Actuator;
use crate::chambers::Chambers;
use crate::end_stops::EndStops;
use crate::error::{ParamError, non_negative, positive};
use crate::fluid::Fluid;
use crate::friction::{Friction, FrictionCoefficients, FrictionShape};
use crate::orifice::{DEFAULT_TRANSITION_PRESSURE, flow_coefficient};
use crate::relief::ReliefValve;
use crate::valve::{Edges, Supply, Valve};
use std::f64::consts::PI;

/// Generates a flat struct of named `f64` fields with defaults, and name-based access.
macro_rules! flat_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[doc = $doc:expr])* $field:ident = $default:expr, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: f64, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $name {
            /// The field names, in declaration order.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// The value of the field called `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $( stringify!($field) => Some(self.$field), )*
                    _ => None,
                }
            }

            /// Sets the field called `name`; `false` when there is no such field.
            fn set_field(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $( stringify!($field) => { self.$field = value; true } )*
                    _ => false,
                }
            }
        }
    };
}

flat_params! {
    /// The hydraulic circuit of one actuator: supply, oil, valve, friction and end stops.
    pub struct CircuitParams {
        /// Supply pressure p_S (Pa, absolute). HIAB crane: 190 bar.
        supply_pressure = 190e5,
        /// Return pressure p_R (Pa, absolute). HIAB crane: 10 bar.
        return_pressure = 10e5,
        /// Oil bulk modulus β (Pa). HIAB crane: 800 MPa (oil with hoses).
        bulk_modulus = 800e6,
        /// Absolute pressure below which the effective bulk modulus drops (Pa). Design: 0.5 bar.
        cavitation_pressure = 0.5e5,
        /// β_eff(0)/β of fully cavitated oil. Design: 1e-3, small enough that a cavitating
        /// chamber holds its pressure near zero, large enough to refill it smoothly.
        bulk_modulus_floor = 1e-3,
        /// Internal leakage coefficient c_l (m³/(s·Pa)). HIAB crane: 1e-16 (practically none).
        leakage = 1e-16,
        /// Relief-valve cracking pressure of each chamber (Pa, absolute). Design: 210 bar, 20 bar
        /// above supply, the usual margin for a secondary (port) relief valve.
        relief_pressure = 210e5,
        /// Relief conductance (m³/(s·Pa)). Design: the valve's nominal 100 L/min at 10 bar above
        /// cracking.
        relief_conductance = 100.0 / 60_000.0 / 10e5,
        /// Pressure band over which the relief valve opens (Pa). Design: 1 bar.
        relief_blend = 1e5,
        /// Flow coefficient of edge P→A (m³/(s·√Pa)). HIAB crane: 100 L/min at 70 bar.
        c_p1 = flow_coefficient(100.0 / 60_000.0, 70e5),
        /// Flow coefficient of edge A→T (m³/(s·√Pa)). HIAB crane: as c_p1.
        c_n1 = flow_coefficient(100.0 / 60_000.0, 70e5),
        /// Flow coefficient of edge P→B (m³/(s·√Pa)). HIAB crane: as c_p1.
        c_p2 = flow_coefficient(100.0 / 60_000.0, 70e5),
        /// Flow coefficient of edge B→T (m³/(s·√Pa)). HIAB crane: as c_p1.
        c_n2 = flow_coefficient(100.0 / 60_000.0, 70e5),
        /// Null-leakage coefficient of edge P→A (m³/(s·√Pa)). Design: 0, a critically centred
        /// spool; a worn or underlapped valve passes about 0.5 L/min at 70 bar (about 3e-9).
        null_leakage_p1 = 0.0,
        /// Null-leakage coefficient of edge A→T (m³/(s·√Pa)). Design: 0.
        null_leakage_n1 = 0.0,
        /// Null-leakage coefficient of edge P→B (m³/(s·√Pa)). Design: 0.
        null_leakage_p2 = 0.0,
        /// Null-leakage coefficient of edge B→T (m³/(s·√Pa)). Design: 0.
        null_leakage_n2 = 0.0,
        /// Spool natural frequency (Hz). HIAB crane: 30 Hz.
        spool_natural_frequency_hz = 30.0,
        /// Spool damping ratio. HIAB crane: 0.707.
        spool_damping = 0.707,
        /// Slew-rate limit of the spool reference (1/s). HIAB crane: 100 /s.
        slew_rate = 100.0,
        /// Time constant of the slew-rate limiter's final approach (s). Design: 0.5 ms, ten
        /// times faster than the 30 Hz spool, so the limiter adds no visible lag.
        limiter_time_constant = 5e-4,
        /// Transition pressure of the regularised orifice root (Pa). Design: 0.5 bar.
        transition_pressure = DEFAULT_TRANSITION_PRESSURE,
        /// Coulomb friction F_C+ (N). HIAB crane: 4000 N.
        coulomb_pos = 4000.0,
        /// Coulomb friction F_C− (N). HIAB crane: 4000 N.
        coulomb_neg = 4000.0,
        /// Friction offset k_0 (N). HIAB crane: 0.
        friction_offset = 0.0,
        /// Viscous friction b+ (N·s/m). HIAB crane: 3000.
        viscous_pos = 3000.0,
        /// Viscous friction b− (N·s/m). HIAB crane: 3000.
        viscous_neg = 3000.0,
        /// Static friction F_S+ (N). HIAB crane: 0.
        static_pos = 0.0,
        /// Static friction F_S− (N). HIAB crane: 0.
        static_neg = 0.0,
        /// Steady-state bristle deflection z_ss (m). HIAB crane: 5e-4 m.
        bristle_saturation = 5e-4,
        /// Switching constant δ_1 (s/m). HIAB crane: 3e4 s/m.
        switching = 3e4,
        /// Viscous shape factor φ_v. HIAB crane: 5.
        viscous_gain = 5.0,
        /// Static shape constant δ of φ_f (1/N). HIAB crane: 1.
        static_gain = 1.0,
        /// Rate of the low-pass of |v| in the switching function (1/s). HIAB crane: 10.
        speed_filter_rate = 10.0,
        /// End-stop stiffness (N/m). Design: 2e8 N/m, a steel stop behind the rod seal, about
        /// 30 times the oil column of the default cylinder.
        end_stop_stiffness = 2e8,
        /// End-stop damping (N·s/m). Design: 2e5 N·s/m, about critical for a 100 kg load.
        end_stop_damping = 2e5,
        /// Penetration over which the end-stop damping ramps in (m). Design: 1 mm.
        end_stop_damping_ramp = 1e-3,
    }
}

flat_params! {
    /// Geometry of a double-acting asymmetric cylinder.
    pub struct CylinderGeometry {
        /// Piston (bore) diameter (m). HIAB crane lift cylinder: 80 mm.
        bore = 0.080,
        /// Rod diameter (m). HIAB crane lift cylinder: 45 mm.
        rod_diameter = 0.045,
        /// Stroke (m). HIAB crane lift cylinder: 0.59 m.
        stroke = 0.59,
        /// Dead (hose) volume of chamber A (m³). HIAB crane lift cylinder: 3 L.
        dead_volume_a = 3e-3,
        /// Dead (hose) volume of chamber B (m³). HIAB crane lift cylinder: 3 L.
        dead_volume_b = 3e-3,
    }
}

flat_params! {
    /// Geometry of a vane-type rotary actuator.
    pub struct RotaryGeometry {
        /// Volumetric displacement D (m³/rad). Design: 5e-4 m³/rad, 9 kN·m at 180 bar, the class
        /// of the shoulder and wrist joints of a heavy-duty arm.
        displacement = 5e-4,
        /// Angular range between the end stops (rad). Design: 270°, a single-vane actuator.
        angular_range = 1.5 * PI,
        /// Dead (hose) volume of chamber A (m³). Design: 1 L.
        dead_volume_a = 1e-3,
        /// Dead (hose) volume of chamber B (m³). Design: 1 L.
        dead_volume_b = 1e-3,
    }
}

/// Equivalent lever (m) that maps the crane cylinder's friction and end stops to a rotary
/// actuator: forces × r give torques, lengths / r give angles. Design: 0.1 m.
const ROTARY_LEVER: f64 = 0.1;

impl CircuitParams {
    /// The default circuit with friction and end stops mapped to rotary units (N·m, rad) through
    /// an equivalent lever of 0.1 m.
    pub fn rotary() -> Self {
        let r = ROTARY_LEVER;
        let d = Self::default();
        Self {
            coulomb_pos: d.coulomb_pos * r,
            coulomb_neg: d.coulomb_neg * r,
            friction_offset: d.friction_offset * r,
            viscous_pos: d.viscous_pos * r * r,
            viscous_neg: d.viscous_neg * r * r,
            static_pos: d.static_pos * r,
            static_neg: d.static_neg * r,
            bristle_saturation: d.bristle_saturation / r,
            switching: d.switching * r,
            static_gain: d.static_gain / r,
            end_stop_stiffness: d.end_stop_stiffness * r * r,
            end_stop_damping: d.end_stop_damping * r * r,
            end_stop_damping_ramp: d.end_stop_damping_ramp / r,
            ..d
        }
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for name in [
            "supply_pressure",
            "bulk_modulus",
            "cavitation_pressure",
            "bulk_modulus_floor",
            "relief_conductance",
            "relief_blend",
            "spool_natural_frequency_hz",
            "spool_damping",
            "slew_rate",
            "limiter_time_constant",
            "transition_pressure",
            "bristle_saturation",
            "speed_filter_rate",
            "end_stop_stiffness",
            "end_stop_damping_ramp",
        ] {
            positive(name, self.get(name).unwrap_or(f64::NAN))?;
        }
        for name in [
            "return_pressure",
            "leakage",
            "c_p1",
            "c_n1",
            "c_p2",
            "c_n2",
            "null_leakage_p1",
            "null_leakage_n1",
            "null_leakage_p2",
            "null_leakage_n2",
            "coulomb_pos",
            "coulomb_neg",
            "viscous_pos",
            "viscous_neg",
            "static_pos",
            "static_neg",
            "switching",
            "viscous_gain",
            "static_gain",
            "end_stop_damping",
        ] {
            non_negative(name, self.get(name).unwrap_or(f64::NAN))?;
        }
        if !self.friction_offset.is_finite() {
            return Err(ParamError::new("friction_offset", "must be finite"));
        }
        if self.bulk_modulus_floor > 1.0 {
            return Err(ParamError::new("bulk_modulus_floor", "must be at most 1"));
        }
        if self.return_pressure >= self.supply_pressure {
            return Err(ParamError::new(
                "supply_pressure",
                format!("must exceed return_pressure ({} Pa)", self.return_pressure),
            ));
        }
        if !(self.relief_pressure.is_finite() && self.relief_pressure > self.supply_pressure) {
            return Err(ParamError::new(
                "relief_pressure",
                format!(
                    "must be finite and exceed supply_pressure ({} Pa)",
                    self.supply_pressure
                ),
            ));
        }
        Ok(())
    }

    /// The actuator model for chambers of areas `area_a`, `area_b` over `stroke`.
    fn actuator(
        &self,
        area_a: f64,
        area_b: f64,
        stroke: f64,
        dead_a: f64,
        dead_b: f64,
    ) -> Actuator {
        Actuator {
            supply: Supply {
                supply_pressure: self.supply_pressure,
                return_pressure: self.return_pressure,
            },
            valve: Valve {
                flow: Edges {
                    p1: self.c_p1,
                    n1: self.c_n1,
                    p2: self.c_p2,
                    n2: self.c_n2,
                },
                null_leakage: Edges {
                    p1: self.null_leakage_p1,
                    n1: self.null_leakage_n1,
                    p2: self.null_leakage_p2,
                    n2: self.null_leakage_n2,
                },
                natural_frequency: 2.0 * PI * self.spool_natural_frequency_hz,
                damping: self.spool_damping,
                slew_rate: self.slew_rate,
                limiter_time_constant: self.limiter_time_constant,
                transition_pressure: self.transition_pressure,
            },
            chambers: Chambers {
                area_a,
                area_b,
                stroke,
                dead_volume_a: dead_a,
                dead_volume_b: dead_b,
                leakage: self.leakage,
                fluid: Fluid {
                    bulk_modulus: self.bulk_modulus,
                    cavitation_pressure: self.cavitation_pressure,
                    bulk_modulus_floor: self.bulk_modulus_floor,
                },
                relief: ReliefValve {
                    pressure: self.relief_pressure,
                    conductance: self.relief_conductance,
                    blend: self.relief_blend,
                },
            },
            friction: Friction {
                coefficients: FrictionCoefficients {
                    coulomb_pos: self.coulomb_pos,
                    coulomb_neg: self.coulomb_neg,
                    offset: self.friction_offset,
                    viscous_pos: self.viscous_pos,
                    viscous_neg: self.viscous_neg,
                    static_pos: self.static_pos,
                    static_neg: self.static_neg,
                },
                shape: FrictionShape {
                    bristle_saturation: self.bristle_saturation,
                    switching: self.switching,
                    viscous_gain: self.viscous_gain,
                    static_gain: self.static_gain,
                    speed_filter_rate: self.speed_filter_rate,
                },
            },
            end_stops: EndStops {
                stiffness: self.end_stop_stiffness,
                damping: self.end_stop_damping,
                damping_ramp: self.end_stop_damping_ramp,
            },
        }
    }
}

/// Parameters of a valve-controlled double-acting cylinder, flat by name.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CylinderParams {
    /// Cylinder geometry.
    pub geometry: CylinderGeometry,
    /// Hydraulic circuit.
    pub circuit: CircuitParams,
}

/// Parameters of a valve-controlled vane-type rotary actuator, flat by name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotaryParams {
    /// Actuator geometry.
    pub geometry: RotaryGeometry,
    /// Hydraulic circuit, friction and end stops in rotary units.
    pub circuit: CircuitParams,
}

impl Default for RotaryParams {
    fn default() -> Self {
        Self {
            geometry: RotaryGeometry::default(),
            circuit: CircuitParams::rotary(),
        }
    }
}

/// Name-based access shared by the actuator parameter sets.
macro_rules! geometry_and_circuit {
    ($name:ident, $geometry:ident) => {
        impl $name {
            /// Every field name: the geometry's, then the circuit's.
            pub fn field_names() -> impl Iterator<Item = &'static str> {
                $geometry::FIELDS
                    .iter()
                    .chain(CircuitParams::FIELDS.iter())
                    .copied()
            }

            /// The value of the field called `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                self.geometry.get(name).or_else(|| self.circuit.get(name))
            }

            /// A copy with the named fields changed, validated as a whole (so that fields that
            /// constrain each other can change together); on error, the error names the field.
            pub fn with<'a>(
                &self,
                fields: impl IntoIterator<Item = (&'a str, f64)>,
            ) -> Result<Self, ParamError> {
                let mut next = *self;
                for (name, value) in fields {
                    if !(next.geometry.set_field(name, value)
                        || next.circuit.set_field(name, value))
                    {
                        return Err(ParamError::new(name, "unknown parameter"));
                    }
                }
                next.validate()?;
                Ok(next)
            }

            /// Sets the field called `name` and validates the whole set; on error nothing changes.
            pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
                *self = self.with([(name, value)])?;
                Ok(())
            }
        }
    };
}

geometry_and_circuit!(CylinderParams, CylinderGeometry);
geometry_and_circuit!(RotaryParams, RotaryGeometry);

impl CylinderParams {
    /// Piston-side area A_a = π d²/4 (m²).
    pub fn area_a(&self) -> f64 {
        0.25 * PI * self.geometry.bore.powi(2)
    }

    /// Rod-side area A_b = π (d² − d_rod²)/4 (m²).
    pub fn area_b(&self) -> f64 {
        0.25 * PI * (self.geometry.bore.powi(2) - self.geometry.rod_diameter.powi(2))
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let g = &self.geometry;
        for name in CylinderGeometry::FIELDS {
            positive(name, g.get(name).unwrap_or(f64::NAN))?;
        }
        if g.rod_diameter >= g.bore {
            return Err(ParamError::new(
                "rod_diameter",
                format!("must be smaller than bore ({} m)", g.bore),
            ));
        }
        self.circuit.validate()
    }

    /// The actuator model (validate first: this derives, it does not check).
    pub fn actuator(&self) -> Actuator {
        let g = &self.geometry;
        self.circuit.actuator(
            self.area_a(),
            self.area_b(),
            g.stroke,
            g.dead_volume_a,
            g.dead_volume_b,
        )
    }
}

impl RotaryParams {
    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for name in RotaryGeometry::FIELDS {
            positive(name, self.geometry.get(name).unwrap_or(f64::NAN))?;
        }
        self.circuit.validate()
    }

    /// The actuator model, with A_a = A_b = D and the angle as stroke (docs/theory.md §2.3).
    pub fn actuator(&self) -> Actuator {
        let g = &self.geometry;
        self.circuit.actuator(
            g.displacement,
            g.displacement,
            g.angular_range,
            g.dead_volume_a,
            g.dead_volume_b,
        )
    }
}
