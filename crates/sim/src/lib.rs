//! Scenarios of the dual-arm experiment: parsing and validation of scenario files (TOML) into the
//! models they describe. Every error names the dotted key of the entry at fault.
#![deny(missing_docs)]

pub mod arm_setup;
pub mod catalogue;
pub mod closed_loop;
pub mod controllers;
pub mod convert;
pub mod design_report;
pub mod dual_arm_run;
mod error;
pub mod log;
pub mod metrics;
pub mod object;
pub mod plant_setup;
pub mod scenario;
pub mod single_arm_run;
pub mod trajectory;

pub use error::ScenarioError;
pub use scenario::Scenario;
