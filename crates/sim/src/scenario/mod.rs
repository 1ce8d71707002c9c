//! Scenario files: TOML, validated on load, with errors that name the dotted key.
//!
//! - [`spec`]: the typed tables;
//! - [`keys`]: every key's type, unit, default, allowed range and meaning; the validation checks
//!   the ranges from it and `dualarm.scenario_keys()` lists it;
//! - `load`: built-in names and files, `extends` and dotted overrides;
//! - `validate`: the checks on a merged table;
//! - [`show`]: the resolved scenario as TOML annotated with units and the files' comments.
//!
//! A file may start with `extends = "paper"` (a built-in name, or a path relative to the file):
//! its tables are merged over the base's, key by key; arrays and values replace the base's.
//! The merged table is kept, so that a run can save the exact scenario it ran.

pub mod faults;
pub mod keys;
mod load;
pub mod show;
pub mod spec;
mod validate;

pub use spec::*;
use std::collections::BTreeMap;

/// The built-in scenarios: (name, TOML text), from `crates/sim/scenarios/`, compiled into the
/// library (and so into the Python package's core): the one list of them, on both sides.
pub const BUILTIN: &[(&str, &str)] = &[
    ("paper", include_str!("../../scenarios/paper.toml")),
    (
        "single-arm-circle",
        include_str!("../../scenarios/single-arm-circle.toml"),
    ),
    (
        "pick-carry-place",
        include_str!("../../scenarios/pick-carry-place.toml"),
    ),
];

/// A loaded, validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The merged TOML table (after `extends`), as it was validated.
    pub table: toml::Table,
    /// The typed contents.
    pub spec: ScenarioSpec,
    /// The tables `[controller.<name>]` of registered controllers: each controller's own gains,
    /// read by that controller (the shared tables `controller.arm`, `controller.object`, ... are
    /// typed in `spec`).
    pub controller_tables: BTreeMap<String, toml::Table>,
}
