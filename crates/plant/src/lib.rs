//! The dual-arm environment (the paper's Fig. 5): two 7-DoF hydraulic arms whose flanges are welded
//! to one object, simulated exactly. Valve commands in; encoders, strokes, pressures and the wrist
//! wrenches out. Closure equations: `docs/theory.md` §7.
#![deny(missing_docs)]

pub mod dynamics;
pub mod environment;
pub mod error;
pub mod initial;
pub mod integrator;
pub mod model;
pub mod sensors;
pub mod single_arm;
pub mod state;
