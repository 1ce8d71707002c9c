//! Every key of a scenario file with its type, unit, default, allowed range and meaning. The
//! validation checks the ranges from this table and `dualarm.scenario_keys()` lists it; a test
//! keeps it equal to the keys the built-in scenarios use. (The serde structs of [`super::spec`]
//! give each key its Rust type; this table is where its range and unit are stated.)

use crate::error::ScenarioError;

/// What values a key allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Range {
    /// Any finite number (every entry of an array).
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// In the open interval (0, 1).
    OpenUnit,
    /// `[low, high]` with 0 ≤ low ≤ 1 ≤ high: bounds as factors around a nominal value.
    Bounds,
    /// A frequency in (0, f_N) Hz, f_N = 0.5 / `plant.control_period` (the Nyquist frequency).
    BelowNyquist,
    /// Checked where the value is used; the text says by what or what is allowed.
    Other(&'static str),
}

impl Range {
    /// The range as the scenario reference states it.
    pub fn describe(&self) -> String {
        match self {
            Range::Finite => "finite".into(),
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::OpenUnit => "in (0, 1)".into(),
            Range::Bounds => "[low, high], 0 <= low <= 1 <= high".into(),
            Range::BelowNyquist => "in (0, 0.5 / plant.control_period) Hz".into(),
            Range::Other(what) => (*what).into(),
        }
    }
}

/// The declaration of one key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The dotted key (`arm.joints[i].…` for every joint i).
    pub path: &'static str,
    /// Its TOML type.
    pub kind: &'static str,
    /// Its unit ("1" for dimensionless, "" for text and flags).
    pub unit: &'static str,
    /// The value taken when the key is absent; `None` when it is required (or optional with no
    /// value, as a circle's keys on a waypoint path).
    pub default: Option<&'static str>,
    /// The values it allows.
    pub range: Range,
    /// What it means, in one line.
    pub meaning: &'static str,
}

const fn key(
    path: &'static str,
    kind: &'static str,
    unit: &'static str,
    default: Option<&'static str>,
    range: Range,
    meaning: &'static str,
) -> Key {
    Key {
        path,
        kind,
        unit,
        default,
        range,
        meaning,
    }
}

use Range::*;

/// Every key, in the order of a scenario file.
pub const KEYS: &[Key] = &[
    key(
        "world.gravity",
        "3 numbers",
        "m/s²",
        None,
        Finite,
        "Gravitational acceleration in world axes (m/s²).",
    ),
    key(
        "object.mass",
        "number",
        "kg",
        None,
        Other("checked by the object model"),
        "Mass (kg).",
    ),
    key(
        "object.size",
        "3 numbers",
        "m",
        None,
        Other("checked by the object model"),
        "Box edges x, y, z (m).",
    ),
    key(
        "object.inertia",
        "6 numbers",
        "kg·m²",
        None,
        Other("checked by the object model"),
        "Inertia about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).",
    ),
    key(
        "object.com",
        "3 numbers",
        "m",
        Some("[0, 0, 0]"),
        Other("checked by the object model"),
        "Centre of mass in {O} (m); {O} stays at the box's centroid, where the grasps are defined.",
    ),
    key(
        "object.grasp_left",
        "table {xyz, rpy_deg}",
        "m, deg",
        None,
        Other("checked by the object model"),
        "Pose of {T1} (the left grasp) in {O}; {T2} is its mirror image.",
    ),
    key(
        "grasp.kind",
        "text",
        "",
        None,
        Other("\"rigid\" or \"compliant\""),
        "Rigid or compliant.",
    ),
    key(
        "grasp.stiffness",
        "6 numbers",
        "N/m, N·m/rad",
        None,
        Positive,
        "Compliant grasp: stiffness of each wrist's spring on [position; rotation] in {Ti} axes (N/m, N·m/rad).",
    ),
    key(
        "grasp.damping",
        "6 numbers",
        "N·s/m, N·m·s/rad",
        None,
        Positive,
        "Compliant grasp: damping of each wrist (N·s/m, N·m·s/rad).",
    ),
    key(
        "trajectory.kind",
        "text",
        "",
        Some("\"circle\""),
        Other("checked by the path"),
        "Circle or waypoints.",
    ),
    key(
        "trajectory.centre",
        "3 numbers",
        "m",
        None,
        Other("checked by the path"),
        "Circle centre (m).",
    ),
    key(
        "trajectory.radius",
        "number",
        "m",
        None,
        Other("checked by the path"),
        "Circle radius (m).",
    ),
    key(
        "trajectory.period",
        "number",
        "s",
        None,
        Other("checked by the path"),
        "Period T (s).",
    ),
    key(
        "trajectory.hold",
        "number",
        "s",
        None,
        Other("checked by the path"),
        "Hold at the lowest point before the circle starts (s).",
    ),
    key(
        "trajectory.duration",
        "number",
        "s",
        None,
        Positive,
        "Length of the run (s).",
    ),
    key(
        "trajectory.ramp_in_s",
        "number",
        "s",
        Some("0"),
        Other("checked by the path"),
        "Ramp of the path's phase rate from 0 to 2π/T over this time after the hold (s); 0 keeps the paper's velocity step.",
    ),
    key(
        "trajectory.waypoints",
        "array of [t, x, y, z] or of [t, x, y, z, roll, pitch, yaw]",
        "s, m, deg",
        Some("[]"),
        Other("checked by the path"),
        "Waypoints of {O}: `[t, x, y, z]` (s, m, world axes) or, all of them, `[t, x, y, z, roll, pitch, yaw]` (degrees, the rpy_deg convention); times strictly increasing; minimum-jerk in position and in the rotation vector between them.",
    ),
    key(
        "plant.control_period",
        "number",
        "s",
        None,
        Positive,
        "Control period: the valve commands are held over it (s); within [1e-5, 0.1] s.",
    ),
    key(
        "plant.integrator_step",
        "number",
        "s",
        None,
        Positive,
        "Fixed step of the plant integrator (s; fourth order: RK4 with Nyström stage positions); a whole number of steps per control period, from 1 to 10 000.",
    ),
    key(
        "plant.baumgarte_frequency_hz",
        "number",
        "Hz",
        None,
        Positive,
        "Natural frequency of the Baumgarte stabilisation of the closure (Hz).",
    ),
    key(
        "plant.baumgarte_damping",
        "number",
        "1",
        None,
        Positive,
        "Damping ratio of the Baumgarte stabilisation.",
    ),
    key(
        "plant.low_side_fraction",
        "number",
        "1",
        None,
        OpenUnit,
        "Initial pressures: the chamber against the load at this fraction of the supply pressure.",
    ),
    key(
        "plant.engine",
        "text",
        "",
        Some("\"exact\""),
        Other("a name of setup::plant::ENGINES"),
        "The physics engine (`setup::plant::ENGINES`): \"exact\", the closed chain of \
         `dualarm-plant`, or \"rapier\", the rapier3d engine of `dualarm-plant-rapier` (its \
         cylinders always lumped).",
    ),
    key(
        "plant.lumped_cylinders",
        "boolean",
        "",
        Some("false"),
        Other("true or false"),
        "Lump each cylinder's barrel and rod onto the links they pin to, at the start posture, in \
         the exact engine too: the machine the rapier engine simulates.",
    ),
    key(
        "plant.rapier.step",
        "number",
        "s",
        Some("0.00025"),
        Other("> 0, dividing plant.control_period a whole number of times"),
        "One rapier step (s); a whole number of them per control period. The actuators' states \
         advance by one RK4 step over each.",
    ),
    key(
        "plant.rapier.solver_iterations",
        "integer",
        "",
        Some("4"),
        Other("an integer from 1 to 1000"),
        "rapier's solver substeps per step (its num_solver_iterations).",
    ),
    key(
        "plant.rapier.pgs_iterations",
        "integer",
        "",
        Some("1"),
        Other("an integer from 1 to 1000"),
        "Projected Gauss–Seidel sweeps per solver substep (rapier's num_internal_pgs_iterations).",
    ),
    key(
        "log.every",
        "integer",
        "ticks",
        Some("1"),
        Other("an integer from 1 to 1000000"),
        "Keep every N-th tick's row of the log (from the first) and the last: a long run's memory \
         divided by N. The metrics still cover every tick.",
    ),
    key(
        "monitor.enabled",
        "boolean",
        "",
        Some("true"),
        Other("true or false"),
        "Check each joint's encoder against its actuator's stroke in the runs (dual-arm and \
         single-arm), and replace a reading that froze or departed by its partner (docs/usage.md, \
         \"The sensor monitor\").",
    ),
    key(
        "monitor.angle_threshold",
        "number",
        "rad",
        Some("0.002"),
        Positive,
        "Largest disagreement (x − x̂(q))/l′ of a joint's encoder and stroke readings, in joint \
         angle, before one of them is flagged.",
    ),
    key(
        "monitor.freeze_ticks",
        "integer",
        "periods",
        Some("10"),
        Other("an integer from 1 to 1000"),
        "Periods a reading must repeat itself exactly, its partner moving, to be flagged frozen.",
    ),
    key(
        "monitor.freeze_motion",
        "number",
        "rad",
        Some("0.0001"),
        NonNegative,
        "How far the partner reading must move (joint angle) while a reading repeats itself for \
         the reading to be frozen.",
    ),
    key(
        "monitor.pressure_threshold",
        "number",
        "Pa",
        Some("1000000"),
        Positive,
        "Largest jump of a chamber pressure's one-period increment before its transducer is \
         flagged (a step no flow makes in one period).",
    ),
    key(
        "monitor.wrist_threshold",
        "number",
        "N",
        Some("200"),
        Positive,
        "Largest force by which a dead wrist reading, changing again, may differ from its \
         replacement to be handed back at once (otherwise after a freeze window of changes).",
    ),
    key(
        "monitor.valve_check",
        "boolean",
        "",
        Some("true"),
        Other("true or false"),
        "Check each valve's flow against the flows its chambers took after every tick, and \
         rescale the model of one that passes less (docs/theory.md §2.7); false leaves the \
         valves to the controller's gradient laws.",
    ),
    key(
        "monitor.valve_threshold",
        "number",
        "1",
        Some("0.2"),
        Positive,
        "Largest loss of a valve's flow against its model, as a fraction, before its flow \
         coefficients are rescaled to the chambers' flows (for monitor.freeze_ticks periods in \
         a row; docs/theory.md §2.7).",
    ),
    key(
        "monitor.valve_excitation",
        "number",
        "1",
        Some("0.02"),
        Positive,
        "The smallest RMS model flow at which a valve's flow ratio is read, as a fraction of \
         its full opening's.",
    ),
    key(
        "monitor.valve_cutoff_hz",
        "number",
        "Hz",
        Some("24"),
        BelowNyquist,
        "Cut-off of the valve check's filtered derivatives (stroke, pressure force) and of its \
         model flow's low-pass.",
    ),
    key(
        "monitor.valve_averaging",
        "number",
        "s",
        Some("0.02"),
        Positive,
        "Time constant of the valve check's averages of the flows' product and square.",
    ),
    key(
        "sensors.seed",
        "integer",
        "",
        None,
        Other("any integer ≥ 0"),
        "Seed of the noise generator.",
    ),
    key(
        "sensors.encoder_noise",
        "number",
        "rad",
        None,
        NonNegative,
        "Encoder noise (rad).",
    ),
    key(
        "sensors.encoder_bias",
        "number",
        "rad",
        None,
        Finite,
        "Encoder bias (rad).",
    ),
    key(
        "sensors.stroke_noise",
        "number",
        "m or rad",
        None,
        NonNegative,
        "Stroke noise (m, or rad for vanes).",
    ),
    key(
        "sensors.stroke_bias",
        "number",
        "m or rad",
        None,
        Finite,
        "Stroke bias.",
    ),
    key(
        "sensors.pressure_noise",
        "number",
        "Pa",
        None,
        NonNegative,
        "Pressure noise (Pa).",
    ),
    key(
        "sensors.pressure_bias",
        "number",
        "Pa",
        None,
        Finite,
        "Pressure bias (Pa).",
    ),
    key(
        "sensors.force_noise",
        "number",
        "N",
        None,
        NonNegative,
        "Wrist force noise (N).",
    ),
    key(
        "sensors.force_bias",
        "number",
        "N",
        None,
        Finite,
        "Wrist force bias (N).",
    ),
    key(
        "sensors.torque_noise",
        "number",
        "N·m",
        None,
        NonNegative,
        "Wrist torque noise (N·m).",
    ),
    key(
        "sensors.torque_bias",
        "number",
        "N·m",
        None,
        Finite,
        "Wrist torque bias (N·m).",
    ),
    key(
        "sensors.supply_noise",
        "number",
        "Pa",
        Some("0"),
        NonNegative,
        "Supply pressure transducer noise (Pa); the controllers' valve map takes the reading.",
    ),
    key(
        "sensors.supply_bias",
        "number",
        "Pa",
        Some("0"),
        Finite,
        "Supply pressure transducer bias (Pa).",
    ),
    key(
        "controller.kind",
        "text",
        "",
        None,
        Other("a name of the controller registry"),
        "The controller's name: `vdc` (one arm), or a dual-arm controller of the simulator's registry (`pc`, `pc-adaptive`, `cmc`).",
    ),
    key(
        "controller.<name>",
        "table",
        "",
        None,
        Other("checked by that controller"),
        "The own gains of the registered controller <name>: `payload` for pc; the others read the shared tables and take none.",
    ),
    key(
        "controller.uncertainty.inertia",
        "number",
        "1",
        None,
        Positive,
        "Every link's and cylinder body's 13 inertial parameters (and a payload's).",
    ),
    key(
        "controller.uncertainty.bulk_modulus",
        "number",
        "1",
        None,
        Positive,
        "Bulk modulus β.",
    ),
    key(
        "controller.uncertainty.valve_flow",
        "number",
        "1",
        None,
        Positive,
        "Valve flow coefficients.",
    ),
    key(
        "controller.uncertainty.leakage",
        "number",
        "1",
        None,
        NonNegative,
        "Internal leakage coefficient.",
    ),
    key(
        "controller.uncertainty.friction",
        "2 numbers",
        "1",
        None,
        Positive,
        "Friction parameters, alternating over the seven (×first, ×second, ×first, ...).",
    ),
    key(
        "controller.arm.joint_gain",
        "number",
        "1/s",
        None,
        Positive,
        "λ of q̇_r = q̇_d + λ (q_d − q) (1/s).",
    ),
    key(
        "controller.arm.body_gain",
        "2 numbers",
        "N·s/m, N·m·s/rad",
        None,
        Positive,
        "K_b of every body: [linear (N·s/m), angular (N·m·s/rad)], diagonal.",
    ),
    key(
        "controller.arm.pose_gain",
        "number",
        "1/s",
        None,
        Positive,
        "Pose feedback gain of IK mode (i) (1/s).",
    ),
    key(
        "controller.arm.posture_gain",
        "number",
        "1/s",
        None,
        NonNegative,
        "Null-space pull towards the start posture (1/s).",
    ),
    key(
        "controller.arm.joint_weights",
        "7 numbers",
        "1",
        None,
        Positive,
        "IK joint weights (larger moves a joint less).",
    ),
    key(
        "controller.arm.damping_threshold",
        "number",
        "m",
        None,
        NonNegative,
        "Smallest Jacobian singular value below which the IK is damped (m).",
    ),
    key(
        "controller.arm.damping_max",
        "number",
        "m",
        None,
        NonNegative,
        "Largest IK damping (m).",
    ),
    key(
        "controller.arm.rate_gains",
        "7 numbers",
        "m",
        None,
        NonNegative,
        "Valve feedback gain on the stroke-rate error, per joint (k_x).",
    ),
    key(
        "controller.arm.force_gains",
        "7 numbers",
        "m²/(N·s)",
        None,
        NonNegative,
        "Valve feedback gain on the force error, per joint (k_f).",
    ),
    key(
        "controller.arm.friction_states",
        "text",
        "",
        Some("\"required\""),
        Other("\"required\" or \"measured\""),
        "The rate the friction compensation's bristle and speed states integrate: the required rate ẋ_r (the default), or the filtered measured rate ẋ (the HIAB crane model's wiring, which limit-cycles at 26–29 Hz at joint reversals).",
    ),
    key(
        "controller.filters.rate_cutoff_hz",
        "number",
        "Hz",
        None,
        BelowNyquist,
        "Filtered derivative of encoders and strokes (Hz).",
    ),
    key(
        "controller.filters.pressure_cutoff_hz",
        "number",
        "Hz",
        None,
        BelowNyquist,
        "Low-pass of the pressures (Hz).",
    ),
    key(
        "controller.filters.required_rate_cutoff_hz",
        "number",
        "Hz",
        None,
        BelowNyquist,
        "Filtered derivative of the required body twists (Hz).",
    ),
    key(
        "controller.filters.force_rate_cutoff_hz",
        "number",
        "Hz",
        None,
        BelowNyquist,
        "Filtered derivative of the required pressure force (Hz).",
    ),
    key(
        "controller.filters.damping",
        "number",
        "1",
        None,
        Positive,
        "Damping ratio of every second-order filter.",
    ),
    key(
        "controller.adaptation.inertia_gain",
        "number",
        "1",
        None,
        NonNegative,
        "ρ of every body's 13 inertial parameters.",
    ),
    key(
        "controller.adaptation.inertia_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of the inertial parameters: nominal × [low, high].",
    ),
    key(
        "controller.adaptation.friction_gains",
        "7 numbers",
        "1",
        None,
        NonNegative,
        "ρ of the friction parameters, per joint.",
    ),
    key(
        "controller.adaptation.friction_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of the friction parameters: nominal × [low, high].",
    ),
    key(
        "controller.adaptation.bulk_modulus_gain",
        "number",
        "1",
        None,
        NonNegative,
        "ρ of 1/β (Pa⁻² s⁻¹ scale: with the HIAB crane model's 1e-17 it is frozen).",
    ),
    key(
        "controller.adaptation.bulk_modulus_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of 1/β: nominal × [low, high].",
    ),
    key(
        "controller.adaptation.leakage_gain",
        "number",
        "1",
        None,
        NonNegative,
        "ρ of the leakage coefficient.",
    ),
    key(
        "controller.adaptation.leakage_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of the leakage coefficient: nominal × [low, high].",
    ),
    key(
        "controller.adaptation.valve_gains",
        "7 numbers",
        "1",
        None,
        NonNegative,
        "ρ of the valve flow coefficients, per joint.",
    ),
    key(
        "controller.adaptation.valve_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of the valve flow coefficients: nominal × [low, high].",
    ),
    key(
        "controller.object.position_gain",
        "number",
        "1/s",
        None,
        Positive,
        "k_x of eq. (16) (1/s).",
    ),
    key(
        "controller.object.orientation_gain",
        "number",
        "1/s",
        None,
        Positive,
        "k_ω of eq. (16) (1/s).",
    ),
    key(
        "controller.object.internal_force_gain",
        "6 numbers",
        "1",
        None,
        NonNegative,
        "A_fη (diagonal) of eq. (17).",
    ),
    key(
        "controller.object.internal_filter",
        "6 numbers",
        "1/s",
        None,
        Positive,
        "C_fη (diagonal) of eqs. (18)–(19) (1/s).",
    ),
    key(
        "controller.object.velocity_gain",
        "6 numbers",
        "N·s/m, N·m·s/rad",
        None,
        Positive,
        "K_O (diagonal) of eq. (21).",
    ),
    key(
        "controller.object.weight",
        "12 numbers",
        "1",
        None,
        Positive,
        "W_η (diagonal) of eqs. (26)–(27).",
    ),
    key(
        "controller.object.adaptation_gain",
        "13 numbers",
        "1",
        None,
        NonNegative,
        "ρ_O of each of the 13 parameters (the order of θ: mass, first moments, second moments, products, central inertias).",
    ),
    key(
        "controller.object.adaptation_bounds",
        "2 numbers",
        "1",
        None,
        Bounds,
        "Bounds of the mass and the central inertias: initial estimate × [low, high].",
    ),
    key(
        "controller.object.com_bound_m",
        "number",
        "m",
        None,
        NonNegative,
        "How far the centre of mass may sit from {O} in each axis (m), for the bounds of the first and second moments.",
    ),
    key(
        "controller.object.arm_feedback",
        "true/false",
        "",
        Some("true"),
        Other("true or false"),
        "Whether eq. (21) and the adaptation use the velocity the arms are asked for, eq. (14)'s ^O V_r plus the arms' joint-level feedback (true, the default), or eq. (14) literally.",
    ),
    key(
        "controller.object.analytic_feedforward",
        "true/false",
        "",
        Some("false"),
        Other("true or false"),
        "Whether d/dt ^O V_r of eq. (20) forms the desired motion's part analytically and filters E alone (true), or is the filtered derivative of the whole required velocity ^O V_r + c̄, as every arm body's (false, the default).",
    ),
    key(
        "controller.object.estimator",
        "\"paper\" or \"wrist\"",
        "",
        Some("\"paper\""),
        Other("\"paper\" or \"wrist\""),
        "How θ_O adapts: the paper's law (eq. 21's tracking error alone, the default) or with the wrist-sensor estimator's prediction error beside it (docs/theory.md §5.8).",
    ),
    key(
        "controller.object.wrist_filter_rate",
        "number",
        "1/s",
        Some("10.0"),
        Positive,
        "The wrist-sensor estimator's filter rate a of H = a/(s + a).",
    ),
    key(
        "controller.object.wrist_gain",
        "number",
        "(m/s)/N",
        Some("5e-4"),
        NonNegative,
        "The wrist-sensor estimator's γ: its prediction error's weight beside the tracking error.",
    ),
    key(
        "controller.object.projection",
        "\"box\" or \"consistent\"",
        "",
        Some("\"box\""),
        Other("\"box\" or \"consistent\""),
        "What keeps θ̂_O within bounds: each parameter between its bounds alone (\"box\", the default), or the box and then the nearest physically consistent body, its centre of mass within com_bound_m and its central inertia positive definite within the triangle inequalities (docs/theory.md §5.9).",
    ),
    key(
        "controller.object_initial.mass",
        "number",
        "kg",
        None,
        Other("a body: mass > 0, inertia positive definite"),
        "Mass (kg).",
    ),
    key(
        "controller.object_initial.com",
        "3 numbers",
        "m",
        None,
        Other("a body: mass > 0, inertia positive definite"),
        "Centre of mass in {O} (m).",
    ),
    key(
        "controller.object_initial.inertia",
        "6 numbers",
        "kg·m²",
        None,
        Other("a body: mass > 0, inertia positive definite"),
        "Inertia about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg·m²).",
    ),
    key(
        "single_arm.payload_share",
        "number",
        "1",
        None,
        NonNegative,
        "Share of the object's mass and inertia the flange carries (centre of mass at {O}).",
    ),
    key(
        "meta.name",
        "text",
        "",
        None,
        Other("any text"),
        "Short name.",
    ),
    key(
        "meta.description",
        "text",
        "",
        None,
        Other("any text"),
        "One-line description.",
    ),
    key(
        "arm.base",
        "table {xyz, rpy_deg}",
        "m, deg",
        None,
        Other("checked by the arm model"),
        "Base frame of the left arm in the world (the right arm is its mirror image in x = 0).",
    ),
    key(
        "arm.flange",
        "table {xyz, rpy_deg}",
        "m, deg",
        None,
        Other("checked by the arm model"),
        "Flange frame in the last link's frame.",
    ),
    key(
        "arm.posture_deg",
        "7 numbers",
        "deg",
        None,
        Other("checked by the arm model"),
        "Start posture for inverse kinematics.",
    ),
    key(
        "arm.joints[i].name",
        "text",
        "",
        None,
        Other("checked by the arm model"),
        "Human-readable name of joint i (seven joints, from the base out).",
    ),
    key(
        "arm.joints[i].placement",
        "table {xyz, rpy_deg}",
        "m, deg",
        None,
        Other("checked by the arm model"),
        "Joint frame before its rotation, in the previous link's frame.",
    ),
    key(
        "arm.joints[i].limits_deg",
        "2 numbers",
        "deg",
        None,
        Other("checked by the arm model"),
        "Joint limits; for a cylinder joint, the angles of its end stops.",
    ),
    key(
        "arm.joints[i].link",
        "table {mass, com, inertia}",
        "kg, m, kg·m²",
        None,
        Other("checked by the arm model"),
        "The link the joint moves, in its frame.",
    ),
    key(
        "arm.joints[i].rotary",
        "table",
        "",
        None,
        Other("checked by the arm model"),
        "Geometry of a vane actuator driving the joint (displacement, ...).",
    ),
    key(
        "arm.joints[i].cylinder",
        "table {barrel_pin, rod_pin, barrel, rod, hydraulics}",
        "m, kg",
        None,
        Other("checked by the arm model"),
        "The cylinder closed chain driving the joint.",
    ),
    key(
        "arm.link_radii",
        "7 numbers",
        "m",
        Some("a tenth of each link's segment, at least 0.04"),
        Other("each finite and > 0"),
        "Each link's radius as a capsule from its joint to the next (the last to the flange), for the clearance between the arms, the object and the supports.",
    ),
    key(
        "arm.joints[i].hydraulics",
        "table",
        "",
        None,
        Other("checked by the arm model"),
        "Circuit parameters of a rotary actuator that differ from the defaults.",
    ),
    key(
        "supports[i].center",
        "3 numbers",
        "m",
        None,
        Other("finite"),
        "Centre of a fixed box the object can rest on (a table), world axes; the rapier engine only.",
    ),
    key(
        "supports[i].size",
        "3 numbers",
        "m",
        None,
        Other("each > 0"),
        "Its edge lengths along the world's x, y, z.",
    ),
    key(
        "supports[i].friction",
        "number",
        "1",
        None,
        Other(">= 0"),
        "Coulomb friction coefficient between the object and the box.",
    ),
    key(
        "supports[i].restitution",
        "number",
        "1",
        None,
        Other("from 0 to 1"),
        "Restitution coefficient between the object and the box (0: no bounce).",
    ),
    key(
        "faults[i].kind",
        "text",
        "",
        None,
        Other("one of the fault kinds"),
        "What goes wrong: encoder_noise, stroke_noise, pressure_noise, wrist_noise, encoder_bias, pressure_bias, wrist_bias, encoder_freeze, stroke_freeze, pressure_freeze, wrist_dropout, valve_flow_drop, valve_stuck, supply_drop, mass_added (docs/usage.md, \"Faults\").",
    ),
    key(
        "faults[i].start",
        "number",
        "s",
        None,
        Other("finite and >= 0"),
        "When the fault starts (s).",
    ),
    key(
        "faults[i].duration",
        "number",
        "s",
        None,
        Other("finite and > 0"),
        "How long it lasts (s); a supply drop ramps over it and stays, an added mass stays.",
    ),
    key(
        "faults[i].arm",
        "integer",
        "",
        None,
        Other("1 or 2"),
        "The arm: 1 (left) or 2 (right); noise and supply faults without it touch both.",
    ),
    key(
        "faults[i].joint",
        "integer",
        "",
        None,
        Other("1 to 7"),
        "The joint, for the kinds that name one.",
    ),
    key(
        "faults[i].size",
        "number",
        "rad, m, Pa, N, factor, kg",
        None,
        Other("finite; >= 0 for noise, valve_flow_drop, supply_drop, mass_added"),
        "Its size in the units of its kind: a noise's standard deviation, a bias, a valve's flow factor, the supply pressure it drops to (Pa), the mass added (kg).",
    ),
    key(
        "faults[i].axis",
        "text",
        "",
        None,
        Other("\"x\", \"y\" or \"z\"; wrist_bias only"),
        "The wrist force's axis a wrist_bias steps, in the sensor's {Ti} axes: z when absent (the squeeze direction on paper); x carries the weight there.",
    ),
];

/// The value at a dotted key without indices, if present.
pub(super) fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
}

/// The numbers of a value: itself, or an array's entries (integers read as numbers).
fn numbers(value: &toml::Value) -> Vec<f64> {
    match value {
        toml::Value::Float(x) => vec![*x],
        toml::Value::Integer(i) => vec![*i as f64],
        toml::Value::Array(a) => a.iter().flat_map(numbers).collect(),
        _ => Vec::new(),
    }
}

/// Checks every key with a numeric range in `table` (a merged scenario whose shape serde has
/// accepted); the error names the key and states the range.
pub fn check_ranges(table: &toml::Table, control_period: f64) -> Result<(), ScenarioError> {
    let nyquist = 0.5 / control_period;
    for k in KEYS {
        let Some(value) = lookup(table, k.path) else {
            continue;
        };
        let v = numbers(value);
        let ok = |f: &dyn Fn(f64) -> bool| v.iter().all(|x| x.is_finite() && f(*x));
        let pass = match k.range {
            Finite => ok(&|_| true),
            Positive => ok(&|x| x > 0.0),
            NonNegative => ok(&|x| x >= 0.0),
            OpenUnit => ok(&|x| x > 0.0 && x < 1.0),
            Bounds => v.len() == 2 && ok(&|_| true) && 0.0 <= v[0] && v[0] <= 1.0 && v[1] >= 1.0,
            BelowNyquist => ok(&|x| x > 0.0 && x < nyquist),
            Other(_) => true,
        };
        if !pass {
            let need = match k.range {
                BelowNyquist => format!(
                    "in (0, {nyquist}) Hz, below the Nyquist frequency of plant.control_period"
                ),
                Bounds => "[low, high] with 0 <= low <= 1 <= high: the nominal lies inside".into(),
                r => match r {
                    Finite => "finite".into(),
                    _ => format!("finite and {}", r.describe()),
                },
            };
            let got = if v.len() == 1 {
                format!(", got {}", v[0])
            } else {
                String::new()
            };
            let what = if v.len() > 1 && k.range != Bounds {
                "every entry must be"
            } else {
                "must be"
            };
            return Err(ScenarioError::new(k.path, format!("{what} {need}{got}")));
        }
    }
    Ok(())
}
