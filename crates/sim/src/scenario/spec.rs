//! The typed contents of a scenario file: one struct per table, as serde reads them. The units,
//! allowed ranges and meaning of every key are declared in [`super::keys`].

pub use dualarm_vdc_core::gains::{
    AdaptationSpec, ArmControlSpec, ControllerSpec, FilterSpec, ObjectControlSpec,
    ObjectInitialSpec, UncertaintySpec,
};
use serde::Deserialize;
use std::collections::BTreeMap;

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
    /// Each link's radius as a capsule along its segment, for the clearance checks (m); a tenth
    /// of the segment's length, at least 4 cm, by default.
    #[serde(default)]
    pub link_radii: Option<[f64; 7]>,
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
    /// The paper's eq. (29).
    #[default]
    Circle,
    /// Rest-to-rest minimum-jerk moves through `waypoints`.
    Waypoints,
}

/// The path of {O}: the paper's eq. (29) (the default), or waypoints.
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
    /// Waypoints of {O}, `[t, x, y, z]` (s, m, world axes) or, all of them,
    /// `[t, x, y, z, roll, pitch, yaw]` (degrees, the `rpy_deg` convention); times strictly
    /// increasing.
    #[serde(default)]
    pub waypoints: Vec<Vec<f64>>,
}

/// Settings of the simulated plant.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Control period: the valve commands are held over it (s).
    pub control_period: f64,
    /// Fixed step of the plant integrator (s, fourth order: RK4 with Nyström stage positions); a
    /// whole number of steps per control period.
    pub integrator_step: f64,
    /// Natural frequency of the Baumgarte stabilisation of the closure (Hz).
    pub baumgarte_frequency_hz: f64,
    /// Damping ratio of the Baumgarte stabilisation.
    pub baumgarte_damping: f64,
    /// Initial pressures: the chamber against the load at this fraction of the supply pressure.
    pub low_side_fraction: f64,
    /// The physics engine (the set-up's engine table): "exact", the closed chain of
    /// `dualarm-plant`, or "rapier", the rapier3d engine of `dualarm-plant-rapier`.
    #[serde(default = "exact")]
    pub engine: String,
    /// Each cylinder's barrel and rod lumped onto the links they pin to, at the start posture
    /// (`ArmModel::lumped`), in the exact engine too: the machine the rapier engine simulates.
    #[serde(default)]
    pub lumped_cylinders: bool,
    /// The rapier engine's step and solver (its settings, defaults and checks are the engine's).
    #[serde(default)]
    pub rapier: dualarm_plant_rapier::RapierSettings,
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
    /// Encoder noise (rad).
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
    /// Supply pressure transducer noise (Pa).
    #[serde(default)]
    pub supply_noise: f64,
    /// Supply pressure transducer bias (Pa).
    #[serde(default)]
    pub supply_bias: f64,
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
    /// Faults injected into the environment (`[[faults]]`; [`super::faults`]).
    #[serde(default)]
    pub faults: Vec<super::faults::FaultSpec>,
    /// Fixed boxes the object can rest on (`[[supports]]`; the rapier engine only).
    #[serde(default)]
    pub supports: Vec<SupportSpec>,
    /// What the run's log keeps.
    #[serde(default)]
    pub log: LogSpec,
    /// The sensor monitor of the runs, dual-arm and single-arm ([`dualarm_vdc_core::monitor`]).
    #[serde(default)]
    pub monitor: MonitorSpec,
}

/// The sensor monitor: each joint's encoder and stroke checked against each other (docs/usage.md,
/// "The sensor monitor").
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MonitorSpec {
    /// Whether the dual-arm runs check their readings.
    pub enabled: bool,
    /// Largest disagreement of two consistent readings (rad).
    pub angle_threshold: f64,
    /// Periods a reading must repeat itself, its partner moving, to be frozen.
    pub freeze_ticks: u32,
    /// How far its partner must move meanwhile (rad).
    pub freeze_motion: f64,
    /// Largest jump of a chamber pressure's one-period increment (Pa).
    pub pressure_threshold: f64,
    /// Largest force (N) by which a dead wrist reading may differ from its replacement when it
    /// is handed back.
    pub wrist_threshold: f64,
    /// Whether the monitor checks the valves too.
    pub valve_check: bool,
    /// Largest loss of a valve's flow against its model, as a fraction (docs/theory.md §2.7).
    pub valve_threshold: f64,
    /// The smallest RMS model flow a valve's ratio is read at, as a fraction of its full
    /// opening's.
    pub valve_excitation: f64,
    /// Cut-off (Hz) of the valve check's filtered derivatives and of its model flow's low-pass.
    pub valve_cutoff_hz: f64,
    /// Time constant (s) of the valve check's averages.
    pub valve_averaging: f64,
}

impl Default for MonitorSpec {
    /// 2 mrad: about ten standard deviations of the disagreement of `paper`'s readings under the
    /// noise of docs/results.md's false-alarm check (its largest, J6's near a limit: a stroke
    /// noise of 2e-5 m over a lever of 0.095 m/rad, 2.1e-4 rad), and a fifth of the encoder bias
    /// step the monitor must see (0.01 rad). Ten periods (10 ms) frozen over a partner's motion
    /// of 0.1 mrad: a noisy reading never repeats itself bit for bit, and a noise-free one at
    /// rest leaves its partner at rest too. 10 bar for a pressure's increment to jump: eight
    /// standard deviations of the jump under that check's 0.5 bar of noise (its largest in
    /// `paper`, 5.6 bar), sixty times the largest the flows make without noise (0.16 bar), and
    /// half the catalogue's pressure bias step. 200 N for a wrist handed back at once: a tenth of
    /// a grasp's static share on `paper` (m g / 2 = 1975 N); one that disagrees more (the net
    /// wrench moves by up to 350 N in 200 ms on the circle) is handed back once it has changed
    /// every period for a freeze window. A valve below 80 % of its model's flow is rescaled: the
    /// fault-free runs of `paper` read 0.85–1.31 (the low end in the velocity step's wake), the
    /// catalogue's loss 0.70; read while the model flow's RMS exceeds 2 % of the full opening's
    /// (the ratio of two small flows is noise), through 24 Hz filters (the controller's rate
    /// filters') and 20 ms averages, which reach the threshold some 35 ms after a loss.
    fn default() -> Self {
        Self {
            enabled: true,
            angle_threshold: 2e-3,
            freeze_ticks: 10,
            freeze_motion: 1e-4,
            pressure_threshold: 1e6,
            wrist_threshold: 200.0,
            valve_check: true,
            valve_threshold: 0.2,
            valve_excitation: 0.02,
            valve_cutoff_hz: 24.0,
            valve_averaging: 0.02,
        }
    }
}

/// A fixed box the object can rest on, its faces aligned with the world's axes.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Centre of the box in the world (m).
    pub center: [f64; 3],
    /// Edge lengths along the world's x, y, z (m).
    pub size: [f64; 3],
    /// Coulomb friction coefficient between the object and the box.
    pub friction: f64,
    /// Restitution coefficient between the object and the box (0: no bounce, at most 1).
    pub restitution: f64,
}

/// What a run's log keeps (the metrics cover every tick whatever it keeps).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LogSpec {
    /// Keep every `every`-th tick's row (from the first) and the last.
    #[serde(default = "one")]
    pub every: usize,
}

impl Default for LogSpec {
    fn default() -> Self {
        Self { every: 1 }
    }
}

fn one() -> usize {
    1
}

/// The tables of `[controller]` that every controller shares (the typed `ControllerSpec`); any
/// other table there is one controller's own, `[controller.<name>]`.
pub const SHARED_CONTROLLER_TABLES: &[&str] = &[
    "uncertainty",
    "arm",
    "filters",
    "adaptation",
    "object",
    "object_initial",
];
