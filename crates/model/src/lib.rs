//! The shared model of a hydraulic dual-arm machine: what the simulated plant and the controllers
//! both build on, and nothing that either of them keeps as state.
//!
//! - [`spatial`], [`rigid_body`], [`regressor`]: twists [v; ω], wrenches [f; m], the
//!   transformation U, rigid-body dynamics and its linear parametrisation Y θ
//!   (`docs/theory.md` §1.1–§1.4);
//! - [`body_tree`], [`triangle`], [`arm_model`]: the arm as a tree of bodies whose joint
//!   coordinates follow the cylinder triangles, and the immutable [`ArmModel`] with its
//!   algorithms as functions of (model, q, q̇, q̈);
//! - [`ik`], [`urdf`]: inverse kinematics and the URDF export;
//! - [`angle`]: the sine and cosine of a joint angle;
//! - [`cholesky`]: the small fixed-size factorisations the plant and the controllers solve with;
//! - [`internal_force`]: the grasp-wrench algebra of the paper's eqs. (6)–(7), (12), (24)–(27);
//! - [`machine`]: each arm with its joints' actuators, and the held object with its grasps;
//! - [`bits`]: a run's state as exact bits, to save and load it;
//! - [`io`]: what a machine and its controller exchange every period (sensor readings in, valve
//!   commands out).
//!
//! Every quantity is at its frame's origin and in its frame's axes (`docs/theory.md` §1.1).
#![deny(missing_docs)]

pub mod angle;
pub mod arm_model;
pub mod bits;
pub mod body_tree;
pub mod cholesky;
pub mod ik;
pub mod internal_force;
pub mod io;
mod lanes;
pub mod machine;
pub mod mjcf;
pub mod regressor;
pub mod rigid_body;
pub mod spatial;
pub mod triangle;
pub mod urdf;

pub use arm_model::{ArmModel, Cylinder, Link, ModelError};
pub use body_tree::{DOF, Jacobian, JointMatrix, JointVector};
pub use io::{ArmMeasurements, COMMAND_RANGE, Measurements, ValveCommands};
pub use rigid_body::RigidBody;
pub use spatial::{Pose, Twist, Wrench};
