//! The dual-arm environment on the rapier3d physics engine (`rapier3d-f64`): the same machine as
//! the exact plant of `dualarm-plant` (with each cylinder's barrel and rod lumped onto the links
//! they pin to, which a tree of reduced coordinates can carry), simulated by an independent engine
//! that can also touch the world.
//!
//! Each arm is a rapier multibody in reduced coordinates on a fixed base, the object a dynamic
//! rigid body, and each grasp a fixed impulse joint between flange and object: the grasp wrenches
//! are read from those joints' impulses. The hydraulics are those of `dualarm-hydraulics`: each
//! actuator's force acts on the links it joins (a cylinder's as a force pair along its pin line,
//! a vane's as a torque pair), and the actuators' own states advance by RK4 over every rapier
//! step. The object has a box's shape and can rest on fixed supports (tables): the contact forces
//! and its distance to them are part of the truth. rapier's public math types (glam) stay inside this crate: its API is the
//! [`dualarm_plant::environment::Environment`] contract, in nalgebra types.
#![deny(missing_docs)]

pub mod clearance;
mod convert;
mod plant;
mod settings;
mod surroundings;
mod world;

pub use plant::RapierPlant;
pub use settings::RapierSettings;
pub use surroundings::{Support, Surroundings};
