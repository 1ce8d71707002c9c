//! Scenario files: TOML, validated on load, with errors that name the dotted key.
//!
//! A file may start with `extends = "paper"` (a built-in name, or a path relative to the file):
//! its tables are merged over the base's, key by key; arrays and values replace the base's.
//! The merged table is kept, so that a run can save the exact scenario it ran.

use crate::error::{ScenarioError, finite};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The built-in scenarios: (name, TOML text). The files ship inside the Python package.
pub const BUILTIN: &[(&str, &str)] = &[(
    "paper",
    include_str!("../../../python/dualarm/scenarios/paper.toml"),
)];

/// A pose: translation and URDF roll-pitch-yaw angles (R = Rz(yaw) Ry(pitch) Rx(roll)).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (degrees).
    pub rpy_deg: [f64; 3],
}

/// Inertial parameters of a body in its frame.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: [f64; 3],
    /// Inertia about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).
    pub inertia: [f64; 6],
}

/// The barrel and rod of a cylinder-driven joint.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// Barrel pin in the joint frame before its rotation (m).
    pub barrel_pin: [f64; 3],
    /// Rod pin in the joint's link frame (m).
    pub rod_pin: [f64; 3],
    /// Barrel body (origin at the barrel pin, x towards the rod pin).
    pub barrel: BodySpec,
    /// Rod body (origin at the rod pin, axes as the barrel's).
    pub rod: BodySpec,
    /// `CylinderParams` fields that differ from the defaults (the stroke follows from the limits).
    #[serde(default)]
    pub hydraulics: BTreeMap<String, f64>,
}

/// One joint, its link and its actuator.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Human-readable name.
    pub name: String,
    /// Joint frame before its rotation, in the previous link's frame.
    pub placement: PoseSpec,
    /// Joint limits (degrees); for a cylinder joint, the angles of its end stops.
    pub limits_deg: [f64; 2],
    /// The link the joint moves.
    pub link: BodySpec,
    /// `RotaryGeometry` fields of a vane actuator driving the joint.
    pub rotary: Option<BTreeMap<String, f64>>,
    /// The cylinder closed chain driving the joint.
    pub cylinder: Option<CylinderSpec>,
    /// `CircuitParams` fields of a rotary actuator that differ from the defaults.
    pub hydraulics: Option<BTreeMap<String, f64>>,
}

/// The left arm (arm 1); the right arm is its mirror image.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Base frame in the world.
    pub base: PoseSpec,
    /// Flange frame in the last link's frame.
    pub flange: PoseSpec,
    /// Start posture for inverse kinematics (degrees).
    pub posture_deg: [f64; 7],
    /// The seven joints, from the base out.
    pub joints: Vec<JointSpec>,
}

/// The held object.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Box edges x, y, z (m).
    pub size: [f64; 3],
    /// Inertia about the centroid {O}, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).
    pub inertia: [f64; 6],
    /// Pose of {T1} (the left grasp) in {O}; {T2} is its mirror image.
    pub grasp_left: PoseSpec,
}

/// How the flanges hold the object.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum GraspKind {
    /// Welded: a holonomic closure.
    Rigid,
    /// A 6-DoF spring–damper per wrist.
    Compliant,
}

/// The grasp model.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GraspSpec {
    /// Rigid or compliant.
    pub kind: GraspKind,
    /// Compliant grasp: stiffness of each wrist's spring on [position; rotation] in {Ti} axes
    /// (N/m, N·m/rad).
    pub stiffness: [f64; 6],
    /// Compliant grasp: damping of each wrist (N·s/m, N·m·s/rad).
    pub damping: [f64; 6],
}

/// The path of {O}: the seed's eq. (29).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Circle centre (m).
    pub centre: [f64; 3],
    /// Circle radius (m).
    pub radius: f64,
    /// Period T (s).
    pub period: f64,
    /// Hold at the lowest point before the circle starts (s).
    pub hold: f64,
    /// Length of the run (s).
    pub duration: f64,
}

/// Settings of the simulated plant.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Control period: the valve commands are held over it (s).
    pub control_period: f64,
    /// Fixed RK4 step of the plant integrator (s); a whole number of steps per control period.
    pub integrator_step: f64,
    /// Natural frequency of the Baumgarte stabilisation of the closure (Hz).
    pub baumgarte_frequency_hz: f64,
    /// Damping ratio of the Baumgarte stabilisation.
    pub baumgarte_damping: f64,
    /// Initial pressures: the chamber against the load at this fraction of the supply pressure.
    pub low_side_fraction: f64,
}

/// Sensor noise (standard deviations) and biases; zero means ideal.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Seed of the noise generator.
    pub seed: u64,
    /// Encoder noise and bias (rad).
    pub encoder_noise: f64,
    /// Encoder bias (rad).
    pub encoder_bias: f64,
    /// Stroke noise (m, or rad for vanes).
    pub stroke_noise: f64,
    /// Stroke bias.
    pub stroke_bias: f64,
    /// Pressure noise (Pa).
    pub pressure_noise: f64,
    /// Pressure bias (Pa).
    pub pressure_bias: f64,
    /// Wrist force noise (N).
    pub force_noise: f64,
    /// Wrist force bias (N).
    pub force_bias: f64,
    /// Wrist torque noise (N·m).
    pub torque_noise: f64,
    /// Wrist torque bias (N·m).
    pub torque_bias: f64,
}

/// Free-form description of a scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Short name.
    pub name: String,
    /// One-line description.
    pub description: String,
}

/// World settings.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Gravitational acceleration in world axes (m/s²).
    pub gravity: [f64; 3],
}

/// Every table of a scenario file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name and description.
    pub meta: Meta,
    /// Gravity.
    pub world: World,
    /// The arm.
    pub arm: ArmSpec,
    /// The object.
    pub object: ObjectSpec,
    /// The grasp.
    pub grasp: GraspSpec,
    /// The path.
    pub trajectory: TrajectorySpec,
    /// The simulated plant.
    pub plant: PlantSpec,
    /// The sensors.
    pub sensors: SensorSpec,
}

/// A loaded, validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The merged TOML table (after `extends`), as it was validated.
    pub table: toml::Table,
    /// The typed contents.
    pub spec: ScenarioSpec,
}

fn parse(text: &str, origin: &str) -> Result<toml::Table, ScenarioError> {
    text.parse::<toml::Table>()
        .map_err(|e| ScenarioError::new("", format!("{origin}: {}", e.message())))
}

/// Merges `over` into `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

impl Scenario {
    /// A built-in scenario by name, or a TOML file by path (anything ending in `.toml`).
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if name_or_path.ends_with(".toml") {
            Self::from_path(Path::new(name_or_path))
        } else {
            Self::from_table(Self::builtin_table(name_or_path)?)
        }
    }

    /// The names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    fn builtin_table(name: &str) -> Result<toml::Table, ScenarioError> {
        let text = BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                ScenarioError::new(
                    "",
                    format!(
                        "no built-in scenario {name:?} (built-in: {})",
                        Self::builtin_names().join(", ")
                    ),
                )
            })?;
        Self::resolve(parse(text, name)?, None)
    }

    /// Loads a scenario file.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::new("", format!("{}: {e}", path.display())))?;
        let table = parse(&text, &path.display().to_string())?;
        Self::from_table(Self::resolve(table, path.parent())?)
    }

    /// Loads a scenario from TOML text; a relative `extends` path is taken from `dir`.
    pub fn from_toml(text: &str, dir: Option<&Path>) -> Result<Self, ScenarioError> {
        Self::from_table(Self::resolve(parse(text, "scenario")?, dir)?)
    }

    /// Applies `extends` recursively.
    fn resolve(mut table: toml::Table, dir: Option<&Path>) -> Result<toml::Table, ScenarioError> {
        let Some(base) = table.remove("extends") else {
            return Ok(table);
        };
        let base = base
            .as_str()
            .ok_or_else(|| ScenarioError::new("extends", "must be a scenario name or path"))?
            .to_owned();
        let mut merged = if base.ends_with(".toml") {
            let path: PathBuf = dir.map_or_else(|| PathBuf::from(&base), |d| d.join(&base));
            let text = std::fs::read_to_string(&path)
                .map_err(|e| ScenarioError::new("extends", format!("{}: {e}", path.display())))?;
            Self::resolve(parse(&text, &path.display().to_string())?, path.parent())?
        } else {
            Self::builtin_table(&base)?
        };
        merge(&mut merged, table);
        Ok(merged)
    }

    /// Validates a merged table.
    pub fn from_table(table: toml::Table) -> Result<Self, ScenarioError> {
        let spec: ScenarioSpec =
            serde_path_to_error::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
                let key = e.path().to_string();
                ScenarioError::new(
                    if key == "." { String::new() } else { key },
                    e.into_inner().to_string(),
                )
            })?;
        let scenario = Self { table, spec };
        scenario.validate()?;
        Ok(scenario)
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.table).unwrap_or_default()
    }

    /// Physical checks beyond the file's shape; the arm and object checks build the models.
    fn validate(&self) -> Result<(), ScenarioError> {
        let s = &self.spec;
        finite("world.gravity", &s.world.gravity)?;
        let t = &s.trajectory;
        finite("trajectory.centre", &t.centre)?;
        for (key, v) in [
            ("trajectory.radius", t.radius),
            ("trajectory.period", t.period),
            ("trajectory.duration", t.duration),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ScenarioError::new(
                    key,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        if !(t.hold.is_finite() && t.hold >= 0.0) {
            return Err(ScenarioError::new(
                "trajectory.hold",
                "must be finite and >= 0",
            ));
        }
        let p = &s.plant;
        for (key, v) in [
            ("plant.control_period", p.control_period),
            ("plant.integrator_step", p.integrator_step),
            ("plant.baumgarte_frequency_hz", p.baumgarte_frequency_hz),
            ("plant.baumgarte_damping", p.baumgarte_damping),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ScenarioError::new(
                    key,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        let ratio = p.control_period / p.integrator_step;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(ScenarioError::new(
                "plant.integrator_step",
                "must divide plant.control_period a whole number of times",
            ));
        }
        if !(p.low_side_fraction > 0.0 && p.low_side_fraction < 1.0) {
            return Err(ScenarioError::new(
                "plant.low_side_fraction",
                "must lie in (0, 1)",
            ));
        }
        for (key, v) in [
            ("grasp.stiffness", &s.grasp.stiffness),
            ("grasp.damping", &s.grasp.damping),
        ] {
            if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(ScenarioError::new(
                    key,
                    "every entry must be finite and > 0",
                ));
            }
        }
        let n = &s.sensors;
        for (key, v) in [
            ("sensors.encoder_noise", n.encoder_noise),
            ("sensors.stroke_noise", n.stroke_noise),
            ("sensors.pressure_noise", n.pressure_noise),
            ("sensors.force_noise", n.force_noise),
            ("sensors.torque_noise", n.torque_noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ScenarioError::new(key, "must be finite and >= 0"));
            }
        }
        finite(
            "sensors",
            &[
                n.encoder_bias,
                n.stroke_bias,
                n.pressure_bias,
                n.force_bias,
                n.torque_bias,
            ],
        )?;
        crate::object::object_model(&s.object)?;
        crate::arm_setup::left_arm(s)?;
        Ok(())
    }
}
