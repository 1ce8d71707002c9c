//! Fluid-power models for heavy-duty hydraulic manipulators (the plant side; no control).
//!
//! Valve-controlled double-acting cylinders and vane-type rotary actuators: orifice flows through
//! a proportional 4/3 valve with second-order spool dynamics, chamber pressure dynamics with
//! leakage, cavitation and relief, end stops, and the Zhu–Piedboeuf friction model in the
//! regressor form the VDC controller adapts. SI units and absolute pressures throughout.
//!
//! Every model is a plain function of (state, input, parameters) with no integrator inside
//! ([`Actuator::derivative`]), so that a multibody plant can integrate the hydraulic states in
//! its own state vector; [`loaded_cylinder`] runs one cylinder on its own with [`integrate`].
//! Equations and sources: `docs/theory.md` §2.1 and the literature it cites (module docs).
#![deny(missing_docs)]

pub mod actuator;
pub mod chambers;
pub mod end_stops;
mod error;
pub mod fluid;
pub mod friction;
pub mod integrate;
pub mod loaded_cylinder;
pub mod orifice;
pub mod params;
pub mod relief;
pub mod spool_motion;
pub mod valve;

pub use actuator::{Actuator, ActuatorDerivative, ActuatorForces, ActuatorState};
pub use error::ParamError;
pub use params::{CircuitParams, CylinderGeometry, CylinderParams, RotaryGeometry, RotaryParams};
pub use spool_motion::SpoolMotion;
