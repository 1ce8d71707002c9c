//! The checks on a merged scenario's data: every key's declared range ([`super::keys`]), then what
//! relates keys to each other. What the scenario builds (the arm, the object, the path, the
//! controller) is checked by building it (`setup::Setup::build`), which names the key at fault.

use super::Scenario;
use super::keys::check_ranges;
use crate::error::ScenarioError;

/// The shortest control period a scenario may ask for (s).
pub const MIN_CONTROL_PERIOD: f64 = 1e-5;
/// The longest (s).
pub const MAX_CONTROL_PERIOD: f64 = 0.1;
/// The most integrator steps per control period.
pub const MAX_SUBSTEPS: usize = 10_000;

impl Scenario {
    /// Checks beyond the file's shape.
    pub(super) fn validate(&self) -> Result<(), ScenarioError> {
        let s = &self.spec;
        let p = &s.plant;
        check_ranges(&self.table, p.control_period)?;
        // Bounds that keep a tick finite in time: a control period the plant's sensors and the
        // controller's filters can run at, and at most MAX_SUBSTEPS integrator steps per tick.
        if !(MIN_CONTROL_PERIOD..=MAX_CONTROL_PERIOD).contains(&p.control_period) {
            return Err(ScenarioError::new(
                "plant.control_period",
                format!(
                    "must be within [{MIN_CONTROL_PERIOD:e}, {MAX_CONTROL_PERIOD}] s, got {}",
                    p.control_period
                ),
            ));
        }
        let ratio = p.control_period / p.integrator_step;
        if !(1.0 - 1e-9..=MAX_SUBSTEPS as f64).contains(&ratio) {
            return Err(ScenarioError::new(
                "plant.integrator_step",
                format!(
                    "must be at most plant.control_period and at least 1/{MAX_SUBSTEPS} of it, got \
                     {} s for a {} s period",
                    p.integrator_step, p.control_period
                ),
            ));
        }
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(ScenarioError::new(
                "plant.integrator_step",
                "must divide plant.control_period a whole number of times",
            ));
        }
        super::faults::check(&s.faults)?;
        if let Some(r) = &s.arm.link_radii
            && !r.iter().all(|x| x.is_finite() && *x > 0.0)
        {
            return Err(ScenarioError::new(
                "arm.link_radii",
                "every entry must be finite and > 0",
            ));
        }
        for (i, support) in s.supports.iter().enumerate() {
            let key = |field: &str| format!("supports[{i}].{field}");
            if !support.center.iter().all(|x| x.is_finite()) {
                return Err(ScenarioError::new(key("center"), "must be finite"));
            }
            if !support.size.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(ScenarioError::new(
                    key("size"),
                    "every entry must be finite and > 0",
                ));
            }
            if !(support.friction.is_finite() && support.friction >= 0.0) {
                return Err(ScenarioError::new(
                    key("friction"),
                    "must be finite and >= 0",
                ));
            }
            if !(0.0..=1.0).contains(&support.restitution) {
                return Err(ScenarioError::new(
                    key("restitution"),
                    "must be from 0 to 1",
                ));
            }
        }
        if !(1..=1_000_000).contains(&s.log.every) {
            return Err(ScenarioError::new(
                "log.every",
                format!("must be an integer from 1 to 1000000, got {}", s.log.every),
            ));
        }
        if !(1..=1000).contains(&s.monitor.freeze_ticks) {
            return Err(ScenarioError::new(
                "monitor.freeze_ticks",
                format!(
                    "must be an integer from 1 to 1000, got {}",
                    s.monitor.freeze_ticks
                ),
            ));
        }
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
        Ok(())
    }
}
