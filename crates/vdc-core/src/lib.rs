//! The controllers of virtual decomposition control (VDC) for hydraulic arms holding an object
//! together: what a machine's control computer runs, built from the shared model
//! (`dualarm-model`) and gains alone.
//!
//! - [`virtual_decomposition`], [`arm_controller`]: the adaptive VDC of one arm (`docs/theory.md` §1.5–§1.7);
//! - [`hydraulic_control`]: VDC of each valve-controlled actuator (§2.2–§2.3);
//! - [`adaptation`], [`filters`], [`joint_reference`]: projection, signal filters, IK modes;
//! - [`monitor`]: each joint's encoder and stroke checked against each other, a failed one replaced;
//! - [`valve_check`]: each valve's flow checked against its chambers, a lost one rescaled;
//! - [`consistent_body`]: the projection that keeps the object's estimate a body (a departure);
//! - [`object_controller`]: compliance motion control of the held object (eqs. 14–28, §5);
//! - [`dual_arm`]: the contract every dual-arm controller keeps ([`dual_arm::DualArmController`]),
//!   and its two implementations, [`pc`] (separate position control) and [`cmc`] (compliance
//!   motion control);
//! - [`gains`], [`nominal`]: a scenario's controller table, and the controllers it builds from
//!   the machine's description (`dualarm-model`) alone.
//!
//! This crate depends on the model and the hydraulic actuator definitions, never on a plant or the
//! simulator: the controller sees sensor readings only.
#![deny(missing_docs)]

pub mod adaptation;
pub mod arm_controller;
pub mod cmc;
pub mod consistent_body;
pub mod dual_arm;
pub mod filters;
pub mod gains;
pub mod hydraulic_control;
pub mod joint_reference;
pub mod monitor;
pub mod nominal;
pub mod object_controller;
pub mod pc;
pub mod valve_check;
pub mod virtual_decomposition;
pub mod wrist_estimator;
