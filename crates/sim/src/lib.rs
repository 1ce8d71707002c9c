//! The simulator of the dual-arm experiment: scenario files, the set-up they describe, the
//! controller registry, the closed loop over any environment, its typed log and metrics.
//!
//! - [`scenario`]: TOML files, their keys and their validation (every error names the key);
//! - [`setup`]: the arm, the object and the plant (on the engine `plant.engine` names);
//! - [`controllers`]: the dual-arm controllers a scenario can name, behind one contract;
//! - [`trajectory`]: the path of {O};
//! - [`faults`]: a scenario's `[[faults]]`, around any environment;
//! - [`sensor_monitor`]: the runs' check of each joint's encoder against its stroke;
//! - [`closed_loop`], [`dual_arm_run`], [`single_arm_run`]: the runs;
//! - [`log`], [`metrics`], [`catalogue`]: declared channels and metrics, and their listing;
//! - [`linearize`]: the loop linearised about a point of a run (A by central differences);
//! - [`agent`]: a learning agent's observation, reward and steps over a dual-arm run;
//! - [`design_report`]: kinematic and static sizing along a scenario's path.
#![deny(missing_docs)]

pub mod agent;
pub mod catalogue;
pub mod clearance;
pub mod closed_loop;
pub mod controllers;
pub mod design_report;
pub mod dual_arm_run;
mod error;
pub mod faults;
pub mod health;
pub mod linearize;
pub mod log;
pub mod metrics;
pub mod scenario;
pub mod sensor_monitor;
pub mod setup;
pub mod single_arm_run;
pub mod snapshot;
pub mod speed;
pub mod trajectory;

pub use error::ScenarioError;
pub use scenario::Scenario;
