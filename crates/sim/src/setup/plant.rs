//! The plant a scenario describes.

use crate::ScenarioError;
use crate::scenario::GraspKind;
use crate::scenario::Scenario;
use crate::scenario::faults::FaultKind;
use crate::setup::Setup;
use crate::setup::arm::left_arm;
use crate::setup::object::object_model;
use dualarm_model::Pose;
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_plant::error::PlantError;
use dualarm_plant::model::{Grasp, PlantModel, PlantSettings};
use dualarm_plant::sensors::SensorModel;
use dualarm_plant::state::PlantState;
use dualarm_plant_rapier::{RapierPlant, Support, Surroundings};
use std::f64::consts::PI;

/// The dual-arm environment of a scenario: the left arm, its mirror image, the object (built
/// once, by [`Setup::build`]).
pub(crate) fn plant_model(scenario: &Scenario) -> Result<PlantModel, ScenarioError> {
    let s = &scenario.spec;
    let left = left_arm(s)?;
    let right = left.mirrored();
    let p = &s.plant;
    Ok(PlantModel {
        arms: [left, right],
        object: object_model(&s.object)?,
        grasp: match s.grasp.kind {
            GraspKind::Rigid => Grasp::Rigid,
            GraspKind::Compliant => Grasp::Compliant {
                stiffness: s.grasp.stiffness.into(),
                damping: s.grasp.damping.into(),
            },
        },
        settings: PlantSettings {
            control_period: p.control_period,
            substeps: (p.control_period / p.integrator_step).round() as usize,
            baumgarte_omega: 2.0 * PI * p.baumgarte_frequency_hz,
            baumgarte_zeta: p.baumgarte_damping,
            low_side_fraction: p.low_side_fraction,
        },
    })
}

/// `model` at rest holding the object at the start of `scenario`'s path: the arms carry its
/// weight, unless it rests there on one of the scenario's supports, which then carries it all
/// (the arms grip it without load: one of the equilibria the statically indeterminate hold has).
pub fn rest_state(model: &PlantModel, setup: &Setup) -> Result<PlantState, ScenarioError> {
    let path = setup.path();
    let start = path.start_pose();
    let carried = if resting_support(setup.scenario(), &start).is_some() {
        0.0
    } else {
        1.0
    };
    model.rest_state_holding(&start, carried, 0.0).map_err(|u| {
        ScenarioError::new(
            path.start_key(),
            format!(
                "the path's start, held at the grasps, is out of reach of arm {} as `arm` \
                 describes it (IK error {:.3e})",
                u.arm + 1,
                u.failure.error
            ),
        )
    })
}

/// The support the object rests on with {O} at `pose`, if any: {O} over the support's top face
/// and the object's lowest point within 1 mm of that face's height.
pub fn resting_support(scenario: &Scenario, pose: &Pose) -> Option<usize> {
    let half = nalgebra::Vector3::from(scenario.spec.object.size) * 0.5;
    let r = pose.rotation.matrix();
    let lowest = pose.translation.z - (0..3).map(|k| r[(2, k)].abs() * half[k]).sum::<f64>();
    scenario.spec.supports.iter().position(|s| {
        let top = s.center[2] + 0.5 * s.size[2];
        let over = (0..2).all(|k| (pose.translation[k] - s.center[k]).abs() <= 0.5 * s.size[k]);
        over && (lowest - top).abs() <= 1e-3
    })
}

/// Why a start state the scenario describes cannot be simulated, named for the arms: it is the
/// arms' geometry and inertias at their rest posture that make the plant's equations singular.
pub fn invalid_start(e: PlantError) -> ScenarioError {
    ScenarioError::new(
        "arm.joints",
        format!("the arms' rest state at the path's start cannot be simulated: {e}"),
    )
}

/// The machine an engine simulates: [`Setup::plant`], with each cylinder's barrel and rod lumped
/// onto the links they pin to at the start posture if `lumped` (the rapier engine cannot hold
/// them as bodies of their own; `plant.lumped_cylinders` asks the exact engine for the same). The
/// controllers keep the set-up's description either way.
pub fn engine_model(setup: &Setup, lumped: bool) -> Result<PlantModel, ScenarioError> {
    let mut model = setup.plant().clone();
    if lumped {
        let start = rest_state(&model, setup)?;
        for (arm, s) in model.arms.iter_mut().zip(&start.arms) {
            arm.model = arm.model.lumped(&s.q);
        }
    }
    Ok(model)
}

/// The dual-arm plant of `setup` on the exact engine, at rest at the start of its path, with its
/// sensors.
pub fn rigid_plant(setup: &Setup) -> Result<RigidPlant, ScenarioError> {
    let scenario = setup.scenario();
    let model = engine_model(setup, scenario.spec.plant.lumped_cylinders)?;
    let state = rest_state(&model, setup)?;
    RigidPlant::with_sensors(model, &state, sensor_model(scenario)).map_err(invalid_start)
}

/// The dual-arm plant of `setup` on the rapier engine, at rest at the start of its path, with
/// its sensors.
pub fn rapier_plant(setup: &Setup) -> Result<RapierPlant, ScenarioError> {
    let scenario = setup.scenario();
    let model = engine_model(setup, true)?;
    let state = rest_state(&model, setup)?;
    RapierPlant::new(
        model,
        &state,
        sensor_model(scenario),
        scenario.spec.plant.rapier,
        surroundings(scenario),
    )
    .map_err(|e| match e {
        // The settings' and the grasp's refusals name their keys; the rest is the start state.
        PlantError::InvalidInput { field, requirement }
            if field.starts_with("plant.") || field.starts_with("grasp.") =>
        {
            ScenarioError::new(field, format!("must be {requirement}"))
        }
        e => invalid_start(e),
    })
}

/// Builds an engine's environment for a set-up, at rest at the path's start.
pub type EngineBuilder = fn(&Setup) -> Result<Box<dyn Environment>, ScenarioError>;

/// An engine a scenario's `plant.engine` can name, and what it can simulate.
pub struct Engine {
    /// Its name in `plant.engine`.
    pub name: &'static str,
    /// Builds its environment.
    pub build: EngineBuilder,
    /// Checks the scenario's settings for it; the error names the key.
    pub check: fn(&Scenario) -> Result<(), ScenarioError>,
    /// Whether the object touches the world: a scenario's supports need it.
    pub contact: bool,
    /// Whether it holds the object by a compliant grasp (`grasp.kind = "compliant"`).
    pub compliant_grasp: bool,
}

/// The engines a scenario's `plant.engine` can name: a new engine is one crate and one line here.
pub const ENGINES: &[Engine] = &[
    Engine {
        name: "exact",
        build: |s| Ok(Box::new(rigid_plant(s)?)),
        check: |_| Ok(()),
        contact: false,
        compliant_grasp: true,
    },
    Engine {
        name: "rapier",
        build: |s| Ok(Box::new(rapier_plant(s)?)),
        check: |s| {
            let p = &s.spec.plant;
            p.rapier
                .steps_per_period(p.control_period)
                .map(|_| ())
                .map_err(|e| setting_error(s, e))
        },
        contact: true,
        compliant_grasp: false,
    },
];

/// An engine's refusal of a setting, naming its key and the value the scenario gives it.
fn setting_error(scenario: &Scenario, e: PlantError) -> ScenarioError {
    match e {
        PlantError::InvalidInput { field, requirement } => {
            let given = field
                .rsplit_once('.')
                .and_then(|(parent, last)| {
                    parent
                        .split('.')
                        .try_fold(&scenario.table, |t, k| t.get(k)?.as_table())
                        .and_then(|t| t.get(last))
                })
                .map(|v| format!(", got {v}"))
                .unwrap_or_default();
            ScenarioError::new(field, format!("must be {requirement}{given}"))
        }
        e => ScenarioError::new("plant", e.to_string()),
    }
}

/// The engine called `name`; the error names `plant.engine` and the known names.
pub fn engine(name: &str) -> Result<&'static Engine, ScenarioError> {
    ENGINES.iter().find(|e| e.name == name).ok_or_else(|| {
        let known: Vec<&str> = ENGINES.iter().map(|e| e.name).collect();
        ScenarioError::new(
            "plant.engine",
            format!("unknown engine {name:?} (known: {})", known.join(", ")),
        )
    })
}

/// The dual-arm environment of a set-up on the engine its `plant.engine` names, at rest at the
/// path's start.
pub fn environment(setup: &Setup) -> Result<Box<dyn Environment>, ScenarioError> {
    let scenario = setup.scenario();
    let inner = (engine(&scenario.spec.plant.engine)?.build)(setup)?;
    let faults = setup.faults();
    if faults.is_empty() {
        return Ok(inner);
    }
    // The wrapper restores and ramps from what the engine was built with.
    let model = setup.plant();
    let supply = model.arms[0].actuators[0].model.supply;
    // A supply dropping to or below the return pressure would stop the run at the fault's
    // start: refused here, naming the entry.
    for (i, f) in faults.iter().enumerate() {
        if f.kind == FaultKind::SupplyDrop && f.size <= supply.return_pressure {
            return Err(ScenarioError::new(
                format!("faults[{i}].size"),
                format!(
                    "a supply drop must end above the return pressure ({} Pa), got {} Pa",
                    supply.return_pressure, f.size
                ),
            ));
        }
    }
    let supply = supply.supply_pressure;
    let faulty = crate::faults::Faulty::new(
        inner,
        faults.to_vec(),
        scenario.spec.sensors.seed,
        supply,
        model.object.body,
    )
    .map_err(invalid_start)?;
    Ok(Box::new(faulty))
}

/// The object's box and the supports a scenario describes.
pub fn surroundings(scenario: &Scenario) -> Surroundings {
    Surroundings {
        object_size: scenario.spec.object.size.into(),
        supports: scenario
            .spec
            .supports
            .iter()
            .map(|s| Support {
                center: s.center.into(),
                size: s.size.into(),
                friction: s.friction,
                restitution: s.restitution,
            })
            .collect(),
    }
}

/// The sensors a scenario describes.
pub fn sensor_model(scenario: &Scenario) -> SensorModel {
    let n = &scenario.spec.sensors;
    SensorModel {
        seed: n.seed,
        encoder: (n.encoder_noise, n.encoder_bias),
        stroke: (n.stroke_noise, n.stroke_bias),
        pressure: (n.pressure_noise, n.pressure_bias),
        force: (n.force_noise, n.force_bias),
        torque: (n.torque_noise, n.torque_bias),
        supply: (n.supply_noise, n.supply_bias),
    }
}

/// The scenario's machine as MJCF ([`dualarm_model::mjcf`]): both arms with their cylinders
/// lumped onto the links they pin to at the start posture, the object welded to both flanges,
/// `qpos0` the start (the arms' angles of the rest state, the object at the path's start).
pub fn mjcf(setup: &Setup) -> Result<String, ScenarioError> {
    use dualarm_model::mjcf::{MjcfMachine, machine_mjcf};
    let scenario = setup.scenario();
    let model = setup.plant();
    let start = rest_state(model, setup)?;
    let q0 = [start.arms[0].q, start.arms[1].q];
    let lumped = [0, 1].map(|i| model.arms[i].model.lumped(&q0[i]));
    let o = &start.object;
    let size = &scenario.spec.object.size;
    Ok(machine_mjcf(
        &MjcfMachine {
            arms: [&lumped[0], &lumped[1]],
            q0,
            object: model.object.body,
            size: nalgebra::Vector3::new(size[0], size[1], size[2]),
            object_pose: Pose::new(o.orientation.to_rotation_matrix(), o.position),
            grasp: [model.object.grasp_left, model.object.grasp_right],
            timestep: model.settings.control_period,
        },
        &format!("dualarm_{}", scenario.spec.meta.name),
    ))
}
