//! Scenario files: TOML, validated on load, with errors that name the dotted key.
//!
//! A file may start with `extends = "paper"` (a built-in name, or a path relative to the file):
//! its tables are merged over the base's, key by key; arrays and values replace the base's.
//! The merged table is kept, so that a run can save the exact scenario it ran.

use crate::error::{ScenarioError, finite};
pub use dualarm_vdc_core::gains::{
    AdaptationSpec, ArmControlSpec, ControllerSpec, FilterSpec, ObjectControlSpec,
    ObjectInitialSpec, UncertaintySpec,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The built-in scenarios: (name, TOML text). The files ship inside the Python package.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "paper",
        include_str!("../../../python/dualarm/scenarios/paper.toml"),
    ),
    (
        "single-arm-circle",
        include_str!("../../../python/dualarm/scenarios/single-arm-circle.toml"),
    ),
];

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
    /// Inertia about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).
    pub inertia: [f64; 6],
    /// Centre of mass in {O} (m); {O} stays at the box's centroid, where the grasps are defined.
    #[serde(default)]
    pub com: [f64; 3],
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

/// Which path {O} follows.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum TrajectoryKind {
    /// The seed's eq. (29).
    #[default]
    Circle,
    /// Rest-to-rest minimum-jerk moves through `waypoints`.
    Waypoints,
}

/// The path of {O}: the seed's eq. (29) (the default), or waypoints.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Circle or waypoints.
    #[serde(default)]
    pub kind: TrajectoryKind,
    /// Circle centre (m).
    #[serde(default)]
    pub centre: Option<[f64; 3]>,
    /// Circle radius (m).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Period T (s).
    #[serde(default)]
    pub period: Option<f64>,
    /// Hold at the lowest point before the circle starts (s).
    #[serde(default)]
    pub hold: Option<f64>,
    /// Length of the run (s).
    pub duration: f64,
    /// Ramp of the path's phase rate from 0 to 2π/T over this time after the hold (s); 0 keeps
    /// the paper's velocity step.
    #[serde(default)]
    pub ramp_in_s: f64,
    /// Waypoints `[t, x, y, z]` of {O} (s, m, world axes), times strictly increasing.
    #[serde(default)]
    pub waypoints: Vec<[f64; 4]>,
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
    /// The physics engine (`plant_setup::ENGINES`): "exact", the closed chain of `dualarm-plant`.
    #[serde(default = "exact")]
    pub engine: String,
}

fn exact() -> String {
    "exact".into()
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

/// The single-arm experiment: the left arm alone with part of the object welded to its flange.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SingleArmSpec {
    /// Share of the object's mass and inertia the flange carries (centre of mass at {O}).
    pub payload_share: f64,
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
    /// The controller.
    pub controller: ControllerSpec,
    /// The single-arm experiment (needed by `controller.kind = "vdc"`).
    pub single_arm: Option<SingleArmSpec>,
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

/// Sets `key` (dotted, with `[i]` array indices) in `table` to `value`.
fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), ScenarioError> {
    let segments: Vec<&str> = key.split('.').collect();
    if segments.iter().any(|s| s.is_empty()) {
        return Err(ScenarioError::new(key, "is not a dotted key"));
    }
    set_in(table, &segments, key, value)
}

fn set_in(
    table: &mut toml::Table,
    segments: &[&str],
    key: &str,
    value: toml::Value,
) -> Result<(), ScenarioError> {
    let bad = |why: String| ScenarioError::new(key, why);
    let (segment, rest) = segments.split_first().expect("at least one segment");
    let (name, index) = match segment.split_once('[') {
        Some((name, i)) => {
            let i = i
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| bad("has a malformed [index]".into()))?;
            (name, Some(i))
        }
        None => (*segment, None),
    };
    if rest.is_empty() && index.is_none() {
        table.insert(name.to_owned(), value);
        return Ok(());
    }
    // An optional table the file leaves out (a joint's `hydraulics`, say) is created, so that a
    // key inside it can be set; a misspelt name then fails validation, naming the key.
    if index.is_none() && !table.contains_key(name) {
        table.insert(name.to_owned(), toml::Value::Table(toml::Table::new()));
    }
    let child = table
        .get_mut(name)
        .ok_or_else(|| bad(format!("no entry {name:?} to descend into")))?;
    let child = match index {
        Some(i) => {
            let a = child
                .as_array_mut()
                .ok_or_else(|| bad(format!("{name:?} is not an array")))?;
            let len = a.len();
            let slot = a
                .get_mut(i)
                .ok_or_else(|| bad(format!("index {i} is out of range (length {len})")))?;
            if rest.is_empty() {
                *slot = value;
                return Ok(());
            }
            slot
        }
        None => child,
    };
    let t = child
        .as_table_mut()
        .ok_or_else(|| bad(format!("{segment:?} is not a table")))?;
    set_in(t, rest, key, value)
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

    /// This scenario with entries replaced by dotted keys (`object.mass`,
    /// `arm.joints[1].link.mass`), validated again as a whole. A key whose parent does not exist
    /// is refused naming it; an unknown last segment is refused by the validation.
    pub fn with_overrides(
        &self,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        let mut table = self.table.clone();
        for (key, value) in overrides {
            set_dotted(&mut table, key, value.clone())?;
        }
        Self::from_table(table)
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
        crate::trajectory::Path::from_spec(t)?;
        if !(t.duration.is_finite() && t.duration > 0.0) {
            return Err(ScenarioError::new(
                "trajectory.duration",
                format!("must be finite and > 0, got {}", t.duration),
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
        for (key, v) in [
            ("sensors.encoder_bias", n.encoder_bias),
            ("sensors.stroke_bias", n.stroke_bias),
            ("sensors.pressure_bias", n.pressure_bias),
            ("sensors.force_bias", n.force_bias),
            ("sensors.torque_bias", n.torque_bias),
        ] {
            finite(key, &[v])?;
        }
        self.validate_controller()?;
        crate::object::object_model(&s.object)?;
        crate::arm_setup::left_arm(s)?;
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ScenarioError> {
        let s = &self.spec;
        let c = &s.controller;
        let positive = |key: &str, values: &[f64]| -> Result<(), ScenarioError> {
            if values.iter().all(|v| v.is_finite() && *v > 0.0) {
                Ok(())
            } else {
                Err(ScenarioError::new(
                    key,
                    "every entry must be finite and > 0",
                ))
            }
        };
        let non_negative = |key: &str, values: &[f64]| -> Result<(), ScenarioError> {
            if values.iter().all(|v| v.is_finite() && *v >= 0.0) {
                Ok(())
            } else {
                Err(ScenarioError::new(
                    key,
                    "every entry must be finite and >= 0",
                ))
            }
        };
        let bounds = |key: &str, b: &[f64; 2]| -> Result<(), ScenarioError> {
            if b[0].is_finite() && b[1].is_finite() && 0.0 <= b[0] && b[0] <= 1.0 && b[1] >= 1.0 {
                Ok(())
            } else {
                Err(ScenarioError::new(
                    key,
                    "must be [low, high] with 0 <= low <= 1 <= high: the nominal lies inside",
                ))
            }
        };
        let u = &c.uncertainty;
        positive("controller.uncertainty.inertia", &[u.inertia])?;
        positive("controller.uncertainty.bulk_modulus", &[u.bulk_modulus])?;
        positive("controller.uncertainty.valve_flow", &[u.valve_flow])?;
        non_negative("controller.uncertainty.leakage", &[u.leakage])?;
        positive("controller.uncertainty.friction", &u.friction)?;
        let a = &c.arm;
        positive("controller.arm.joint_gain", &[a.joint_gain])?;
        positive("controller.arm.body_gain", &a.body_gain)?;
        positive("controller.arm.pose_gain", &[a.pose_gain])?;
        non_negative("controller.arm.posture_gain", &[a.posture_gain])?;
        positive("controller.arm.joint_weights", &a.joint_weights)?;
        non_negative("controller.arm.damping_threshold", &[a.damping_threshold])?;
        non_negative("controller.arm.damping_max", &[a.damping_max])?;
        non_negative("controller.arm.rate_gains", &a.rate_gains)?;
        non_negative("controller.arm.force_gains", &a.force_gains)?;
        let f = &c.filters;
        let nyquist = 0.5 / s.plant.control_period;
        for (key, v) in [
            ("controller.filters.rate_cutoff_hz", f.rate_cutoff_hz),
            (
                "controller.filters.pressure_cutoff_hz",
                f.pressure_cutoff_hz,
            ),
            (
                "controller.filters.required_rate_cutoff_hz",
                f.required_rate_cutoff_hz,
            ),
            (
                "controller.filters.force_rate_cutoff_hz",
                f.force_rate_cutoff_hz,
            ),
        ] {
            if !(v.is_finite() && v > 0.0 && v < nyquist) {
                return Err(ScenarioError::new(
                    key,
                    format!(
                        "must lie in (0, {nyquist}) Hz, below the Nyquist frequency of plant.control_period"
                    ),
                ));
            }
        }
        positive("controller.filters.damping", &[f.damping])?;
        let d = &c.adaptation;
        non_negative("controller.adaptation.inertia_gain", &[d.inertia_gain])?;
        bounds("controller.adaptation.inertia_bounds", &d.inertia_bounds)?;
        non_negative("controller.adaptation.friction_gains", &d.friction_gains)?;
        bounds("controller.adaptation.friction_bounds", &d.friction_bounds)?;
        non_negative(
            "controller.adaptation.bulk_modulus_gain",
            &[d.bulk_modulus_gain],
        )?;
        bounds(
            "controller.adaptation.bulk_modulus_bounds",
            &d.bulk_modulus_bounds,
        )?;
        non_negative("controller.adaptation.leakage_gain", &[d.leakage_gain])?;
        bounds("controller.adaptation.leakage_bounds", &d.leakage_bounds)?;
        non_negative("controller.adaptation.valve_gains", &d.valve_gains)?;
        bounds("controller.adaptation.valve_bounds", &d.valve_bounds)?;
        let o = &c.object;
        positive("controller.object.position_gain", &[o.position_gain])?;
        positive("controller.object.orientation_gain", &[o.orientation_gain])?;
        non_negative(
            "controller.object.internal_force_gain",
            &o.internal_force_gain,
        )?;
        positive("controller.object.internal_filter", &o.internal_filter)?;
        // Eqs. (18)–(19) run as forward-Euler filters: C_fη Δt < 1 keeps them monotone.
        if o.internal_filter
            .iter()
            .any(|c| c * s.plant.control_period >= 1.0)
        {
            return Err(ScenarioError::new(
                "controller.object.internal_filter",
                format!(
                    "every entry times plant.control_period must be below 1 (entries below {})",
                    1.0 / s.plant.control_period
                ),
            ));
        }
        positive("controller.object.velocity_gain", &o.velocity_gain)?;
        positive("controller.object.weight", &o.weight)?;
        non_negative("controller.object.adaptation_gain", &o.adaptation_gain)?;
        bounds("controller.object.adaptation_bounds", &o.adaptation_bounds)?;
        non_negative("controller.object.com_bound_m", &[o.com_bound_m])?;
        crate::convert::body(
            "controller.object_initial",
            &BodySpec {
                mass: c.object_initial.mass,
                com: c.object_initial.com,
                inertia: c.object_initial.inertia,
            },
        )?;
        let engines = crate::plant_setup::engine_names();
        if !engines.contains(&s.plant.engine.as_str()) {
            return Err(ScenarioError::new(
                "plant.engine",
                format!(
                    "unknown engine {:?} (known: {})",
                    s.plant.engine,
                    engines.join(", ")
                ),
            ));
        }
        if c.kind != "vdc" {
            crate::controllers::entry(&c.kind)?;
        }
        if s.single_arm.is_none() && c.kind == "vdc" {
            return Err(ScenarioError::new(
                "single_arm",
                "controller.kind = \"vdc\" runs one arm and needs the single_arm table",
            ));
        }
        if let Some(sa) = &s.single_arm {
            non_negative("single_arm.payload_share", &[sa.payload_share])?;
        }
        Ok(())
    }
}
