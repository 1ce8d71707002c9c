//! The checks on a merged scenario: every key's declared range ([`super::keys`]), then what
//! relates keys to each other, then the models the arm, the object and the path build (which name
//! the key at fault themselves).

use super::keys::check_ranges;
use super::{BodySpec, Scenario};
use crate::error::ScenarioError;

impl Scenario {
    /// Checks beyond the file's shape.
    pub(super) fn validate(&self) -> Result<(), ScenarioError> {
        let s = &self.spec;
        let p = &s.plant;
        check_ranges(&self.table, p.control_period)?;
        let ratio = p.control_period / p.integrator_step;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(ScenarioError::new(
                "plant.integrator_step",
                "must divide plant.control_period a whole number of times",
            ));
        }
        crate::setup::plant::engine(&p.engine)?;
        let c = &s.controller;
        // Eqs. (18)–(19) run as forward-Euler filters: C_fη Δt < 1 keeps them monotone.
        if c.object
            .internal_filter
            .iter()
            .any(|f| f * p.control_period >= 1.0)
        {
            return Err(ScenarioError::new(
                "controller.object.internal_filter",
                format!(
                    "every entry times plant.control_period must be below 1 (entries below {})",
                    1.0 / p.control_period
                ),
            ));
        }
        crate::setup::body::body(
            "controller.object_initial",
            &BodySpec {
                mass: c.object_initial.mass,
                com: c.object_initial.com,
                inertia: c.object_initial.inertia,
            },
        )?;
        if c.kind == "vdc" {
            if s.single_arm.is_none() {
                return Err(ScenarioError::new(
                    "single_arm",
                    "controller.kind = \"vdc\" runs one arm and needs the single_arm table",
                ));
            }
        } else {
            crate::controllers::entry(&c.kind)?;
        }
        for (name, own) in &self.controller_tables {
            (crate::controllers::entry(name)?.check_table)(own).map_err(|e| {
                let key = match e.key {
                    "" => format!("controller.{name}"),
                    k => format!("controller.{name}.{k}"),
                };
                ScenarioError::new(key, e.message)
            })?;
        }
        crate::trajectory::Path::from_spec(&s.trajectory)?;
        crate::setup::object::object_model(&s.object)?;
        crate::setup::arm::left_arm(s)?;
        Ok(())
    }
}
