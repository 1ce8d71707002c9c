//! What a scenario describes, built once into the models the plant, the controllers and the runs
//! take ([`Setup`]): [`arm`] (the left arm and its actuators; the right arm is its mirror image),
//! [`object`] (the held object and its grasps), [`body`] (inertial parameters and poses as a file
//! writes them) and [`plant`] (the plant model, its rest state, its sensors and the engine
//! `plant.engine` names).

pub mod arm;
pub mod body;
pub mod object;
pub mod plant;

use crate::ScenarioError;
use crate::controllers::{self, ControllerEntry};
use crate::scenario::faults::{Fault, check};
use crate::scenario::{BodySpec, GraspKind, SHARED_CONTROLLER_TABLES, Scenario};
use crate::trajectory::Path;
use dualarm_model::DOF;
use dualarm_plant::model::PlantModel;
use dualarm_plant_rapier::clearance::{default_link_radius, link_segments};

/// A scenario built: its plant model, path, checked faults, controller and link radii, which
/// every environment, run, watch and report of it reads instead of building them again. Building
/// it is the last step of a scenario's validation: a scenario that builds can be run.
#[derive(Clone, Debug)]
pub struct Setup {
    scenario: Scenario,
    plant: PlantModel,
    path: Path,
    faults: Vec<Fault>,
    controller: &'static ControllerEntry,
    link_radii: [f64; DOF],
}

impl Setup {
    /// Builds what `scenario` describes; the error names the key at fault.
    pub fn build(scenario: &Scenario) -> Result<Self, ScenarioError> {
        Self::of(scenario.clone())
    }

    /// Builds what `scenario` describes, keeping it (no copy: scenarios are built in loops, by
    /// sweeps, comparisons and the fuzz).
    pub fn of(scenario: Scenario) -> Result<Self, ScenarioError> {
        let s = &scenario.spec;
        let engine = plant::engine(&s.plant.engine)?;
        (engine.check)(&scenario)?;
        if !engine.compliant_grasp && s.grasp.kind != GraspKind::Rigid {
            return Err(ScenarioError::new(
                "grasp.kind",
                format!(
                    "must be \"rigid\" on the {:?} engine (its grasps are welds)",
                    engine.name
                ),
            ));
        }
        if !engine.contact && !s.supports.is_empty() {
            let with_contact: Vec<&str> = plant::ENGINES
                .iter()
                .filter(|e| e.contact)
                .map(|e| e.name)
                .collect();
            return Err(ScenarioError::new(
                "supports",
                format!(
                    "the {:?} engine has no contact with the world: supports need plant.engine = \
                     {}",
                    engine.name,
                    with_contact.join(" or ")
                ),
            ));
        }
        let controller = controllers::entry(&s.controller.kind)?;
        if !controller.is_dual_arm() && s.single_arm.is_none() {
            return Err(ScenarioError::new(
                "single_arm",
                format!(
                    "controller.kind = {:?} runs one arm and needs the single_arm table",
                    controller.name
                ),
            ));
        }
        for (name, own) in &scenario.controller_tables {
            let entry = controllers::entry(name).map_err(|_| {
                let known: Vec<&str> = controllers::REGISTRY.iter().map(|e| e.name).collect();
                ScenarioError::new(
                    format!("controller.{name}"),
                    format!(
                        "is neither a shared table ({}) nor a controller's own ({})",
                        SHARED_CONTROLLER_TABLES.join(", "),
                        known.join(", ")
                    ),
                )
            })?;
            (entry.check_table)(own).map_err(|e| {
                let key = match e.key {
                    "" => format!("controller.{name}"),
                    k => format!("controller.{name}.{k}"),
                };
                ScenarioError::new(key, e.message)
            })?;
        }
        let c = &s.controller.object_initial;
        body::body(
            "controller.object_initial",
            &BodySpec {
                mass: c.mass,
                com: c.com,
                inertia: c.inertia,
            },
        )?;
        let path = Path::from_spec(&s.trajectory)?;
        let plant = plant::plant_model(&scenario)?;
        let link_radii = s
            .arm
            .link_radii
            .unwrap_or(link_segments(&plant.arms[0].model).map(default_link_radius));
        let faults = check(&s.faults)?;
        Ok(Self {
            faults,
            scenario,
            plant,
            path,
            controller,
            link_radii,
        })
    }

    /// The built-in scenario or file `name_or_path`, loaded and built.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        Self::of(Scenario::load(name_or_path)?)
    }

    /// The scenario it was built from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The dual-arm machine as the scenario describes it (both arms, the object, the grasp, the
    /// plant's settings): what the controllers are told and what an engine simulates, before
    /// an engine lumps the cylinders ([`plant::engine_model`]).
    pub fn plant(&self) -> &PlantModel {
        &self.plant
    }

    /// The path of {O}.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The scenario's faults, checked.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// The registry entry of the scenario's `controller.kind`.
    pub fn controller(&self) -> &'static ControllerEntry {
        self.controller
    }

    /// Each link's radius as a capsule (m): `arm.link_radii`, or a tenth of each link's segment,
    /// at least 4 cm. Both arms have the same.
    pub fn link_radii(&self) -> [f64; DOF] {
        self.link_radii
    }
}
