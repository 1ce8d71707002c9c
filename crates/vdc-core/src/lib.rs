//! The modelling core of virtual decomposition control (VDC): spatial algebra, rigid bodies and
//! the arm model that both the simulated plant and the controllers build on.
//!
//! Twists are [v; ω] and wrenches [f; m], each at its frame's origin and in its frame's axes
//! (`vdc-notes.md` §1.1). This crate never depends on the plant.
#![deny(missing_docs)]

pub mod adaptation;
pub mod arm_controller;
pub mod arm_model;
pub mod arm_vdc;
pub mod body_tree;
pub mod cooperative;
pub mod filters;
pub mod hydraulic_control;
pub mod ik;
pub mod internal_force;
pub mod joint_reference;
pub mod object_controller;
pub mod regressor;
pub mod rigid_body;
pub mod spatial;
pub mod triangle;
pub mod urdf;

pub use arm_model::{ArmModel, Cylinder, Link, ModelError};
pub use body_tree::{DOF, Jacobian, JointMatrix, JointVector};
pub use rigid_body::RigidBody;
pub use spatial::{Pose, Twist, Wrench};
