//! Snapshots of a whole closed loop: what decides a run's future, taken at a tick and set back
//! later ([`ClosedLoop::snapshot`], [`ClosedLoop::restore`]).
//!
//! A [`Snapshot`] is the run itself, cloned, except its log's rows: the environment (the plant's
//! state, its noise generators and caches, the faults' memory), the controller (estimates,
//! filters, integrators, the IK's state, the metric accumulators it keeps), the path, the watch,
//! the clearance watch, the run's metric accumulators, and its log's channels, `every` and
//! counts of ticks and rows. A restored run therefore continues bit for bit as the uninterrupted
//! run did; taking and restoring one copies no row of the log.
//!
//! Its continuous states form a vector in SI units ([`Snapshot::vector`], one name per entry in
//! [`Snapshot::names`]), which [`Snapshot::with_vector`] writes into a copy: the basis of a
//! finite-difference linearisation (perturb, restore, advance one tick, read). What is not in the
//! vector is restored all the same, from the clone; [`Snapshot::discrete`] lists it.
//!
//! To continue a run in another process, [`Snapshot::bits`] names every value of the snapshot
//! that its scenario does not give as exact 64-bit words, and [`Snapshot::with_bits`] writes them
//! into a snapshot of a run built anew from the same scenario ([`bits`]).
//!
//! # The names
//!
//! Arms and joints count from 1, as the error messages do (`arm1`, `J1`), array entries from 0
//! (`theta_O[0]`) or by axis (`[x]`). The plant's entries come first, then the controller's,
//! prefixed by its registry name:
//!
//! | entries | names |
//! |---|---|
//! | each joint of each arm | `arm1.J2.angle` (rad), `.rate` (rad/s), `.p_a`, `.p_b` (Pa), `.spool`, `.spool_rate`, `.spool_reference`, `.friction.bristle`, `.friction.speed` |
//! | the object (dual-arm runs) | `object.position[x]` (m, world), `object.rotation[x]` (rad, see below), `object.velocity[x]` (m/s, {O} axes), `object.angular_velocity[x]` (rad/s, {O} axes) |
//! | each arm's controller | `pc.arm1.J2.q_d`, `.qd_d` (the IK's reference), `pc.arm1.B5.theta[k]` (θ̂ of body 1..13: the seven links, then each cylinder's barrel and rod), `pc.arm1.J2.theta_f[k]`, `.theta_c[k]`, `.theta_v[k]` (friction, cylinder, valve estimates), `pc.arm1.J2.friction.bristle`, `.friction.speed` (the controller's friction states) |
//! | each arm controller's filters | `pc.arm1.J2.force_rate_filter[k]` (the actuator's required-force rate), `pc.arm1.J2.rate_filter[k]`, `.stroke_rate_filter[k]`, `.p_a_filter[k]`, `.p_b_filter[k]` (the measured rates and pressures), `pc.arm1.B5.required_rate_filter[k]` (the body's required-twist rate; the six channels' first delays, then their second): each biquad's two delays, in the units of its input times the filter's gains |
//! | the object controller (`cmc`) | `cmc.theta_O[k]` (θ̂_O), `cmc.eta_filtered[k]`, `cmc.eta_desired_filtered[k]` (η̃, η̃_d: the filters of eqs. 18–19), `cmc.rate_filter[k]` (the required twist's rate, as the arms' `required_rate_filter`); with the wrist estimator `cmc.wrist.twist[k]`, `cmc.wrist.regressor[k]` (column-major, 6 × 13), `cmc.wrist.wrench[k]` (its filters' outputs) |
//!
//! The object's orientation is three entries, the rotation vector of its quaternion (the log
//! map, world axes): minimal coordinates, smooth about the run's orientations (far from a half
//! turn). A vector whose rotation entries are the snapshot's own, bit for bit, keeps the
//! snapshot's quaternion as it was; other entries set the quaternion to their exponential. So
//! `with_vector(vector())` is the snapshot, bit for bit.
//!
//! # Not in the vector (in [`Snapshot::discrete`], restored from the clone)
//!
//! Whether each filter has started (taken its first input), the IK's residual, the noise
//! generators, the faults' memory, a rapier world's
//! solver and contact history, the time and the count of periods, the metric accumulators, the
//! watch and the clearance watch, and the log's counts.

pub mod bits;

use crate::closed_loop::ClosedLoop;
pub(crate) use bits::{
    PrefixedBits, visit_arm_controller_bits, visit_object_controller_bits, visit_record,
};
use dualarm_model::DOF;
use dualarm_model::bits::BitsVisitor;
use dualarm_plant::error::PlantError;
use dualarm_plant::state::{ArmState, PlantState};
use dualarm_vdc_core::arm_controller::ArmControllerState;
use dualarm_vdc_core::object_controller::ObjectControllerState;
use nalgebra::{SVector, UnitQuaternion};
use std::any::Any;
use std::fmt;

/// Sees every continuous state of a part of the run, in a fixed order: to read them, name them
/// or write them. `name` builds the entry's name only when asked (a read of the vector names
/// nothing).
pub trait StateVisitor {
    /// One state, in SI units.
    fn state(&mut self, name: &dyn Fn() -> String, value: &mut f64);
}

/// Visits `values` as `name[k]`, k from 0.
pub fn visit_array(v: &mut dyn StateVisitor, name: &dyn Fn() -> String, values: &mut [f64]) {
    for (k, x) in values.iter_mut().enumerate() {
        v.state(&|| format!("{}[{k}]", name()), x);
    }
}

/// Visits the three `values` as `name[x]`, `name[y]`, `name[z]`.
fn visit_axes(v: &mut dyn StateVisitor, name: &str, values: &mut [f64]) {
    for (x, axis) in values.iter_mut().zip(["x", "y", "z"]) {
        v.state(&|| format!("{name}[{axis}]"), x);
    }
}

/// Prefixes the names of another visitor's states with `prefix` and a dot.
pub struct Prefixed<'a> {
    /// What the names start with (a controller's registry name).
    pub prefix: &'a str,
    /// The visitor the states go to.
    pub inner: &'a mut dyn StateVisitor,
}

impl StateVisitor for Prefixed<'_> {
    fn state(&mut self, name: &dyn Fn() -> String, value: &mut f64) {
        let prefix = self.prefix;
        self.inner.state(&|| format!("{prefix}.{}", name()), value);
    }
}

struct Values(Vec<f64>);

impl StateVisitor for Values {
    fn state(&mut self, _name: &dyn Fn() -> String, value: &mut f64) {
        self.0.push(*value);
    }
}

struct Names(Vec<String>);

impl StateVisitor for Names {
    fn state(&mut self, name: &dyn Fn() -> String, _value: &mut f64) {
        self.0.push(name());
    }
}

/// Writes a vector's entries in order, counting those whose bits differ from the state's.
pub(crate) struct Writer<'a> {
    values: &'a [f64],
    at: usize,
    changed: usize,
}

impl<'a> Writer<'a> {
    /// A writer of `values` from their first entry on.
    pub(crate) fn new(values: &'a [f64]) -> Self {
        Self {
            values,
            at: 0,
            changed: 0,
        }
    }

    /// Entries written so far whose bits differed from the state's.
    pub(crate) fn changed(&self) -> usize {
        self.changed
    }
}

impl StateVisitor for Writer<'_> {
    fn state(&mut self, _name: &dyn Fn() -> String, value: &mut f64) {
        let x = self.values[self.at];
        self.at += 1;
        if x.to_bits() != value.to_bits() {
            self.changed += 1;
            *value = x;
        }
    }
}

/// Visits one arm's plant state (joint by joint: angle, rate, then the actuator's states) as
/// `{arm}.J{j}.…`.
pub fn visit_arm_state(v: &mut dyn StateVisitor, arm: &str, s: &mut ArmState) {
    for j in 0..DOF {
        let n = j + 1;
        let a = &mut s.actuators[j];
        let entries: [(&str, &mut f64); 9] = [
            ("angle", &mut s.q[j]),
            ("rate", &mut s.qd[j]),
            ("p_a", &mut a.pa),
            ("p_b", &mut a.pb),
            ("spool", &mut a.spool.position),
            ("spool_rate", &mut a.spool.velocity),
            ("spool_reference", &mut a.spool.reference),
            ("friction.bristle", &mut a.friction.bristle),
            ("friction.speed", &mut a.friction.speed),
        ];
        for (field, x) in entries {
            v.state(&|| format!("{arm}.J{n}.{field}"), x);
        }
    }
}

/// Visits the dual-arm plant's state: both arms, then the object (its orientation as a rotation
/// vector; see the module's documentation).
pub fn visit_plant_state(v: &mut dyn StateVisitor, s: &mut PlantState) {
    for (i, arm) in s.arms.iter_mut().enumerate() {
        visit_arm_state(v, &format!("arm{}", i + 1), arm);
    }
    let o = &mut s.object;
    visit_axes(v, "object.position", o.position.as_mut_slice());
    let before = o.orientation.scaled_axis();
    let mut rotation = before;
    visit_axes(v, "object.rotation", rotation.as_mut_slice());
    if rotation
        .iter()
        .zip(&before)
        .any(|(a, b)| a.to_bits() != b.to_bits())
    {
        o.orientation = UnitQuaternion::new(rotation);
    }
    let (linear, angular) = o.twist.as_mut_slice().split_at_mut(3);
    visit_axes(v, "object.velocity", linear);
    visit_axes(v, "object.angular_velocity", angular);
}

/// Visits one arm controller's continuous states as `arm{arm}.…` (`arm` from 1): the IK's
/// reference, the bodies' estimates, and each actuator's estimates and friction states.
pub fn visit_arm_controller(v: &mut dyn StateVisitor, arm: usize, s: &mut ArmControllerState) {
    for j in 0..DOF {
        let n = j + 1;
        v.state(&|| format!("arm{arm}.J{n}.q_d"), &mut s.reference.q[j]);
        v.state(&|| format!("arm{arm}.J{n}.qd_d"), &mut s.reference.qd[j]);
    }
    for (b, theta) in s.bodies.iter_mut().enumerate() {
        let n = b + 1;
        visit_array(v, &|| format!("arm{arm}.B{n}.theta"), theta.as_mut_slice());
    }
    for (j, a) in s.actuators.iter_mut().enumerate() {
        let n = j + 1;
        let e = &mut a.estimates;
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.theta_f"),
            e.friction.as_mut_slice(),
        );
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.theta_c"),
            e.cylinder.as_mut_slice(),
        );
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.theta_v"),
            e.valve.as_mut_slice(),
        );
        let f = &mut a.friction;
        v.state(
            &|| format!("arm{arm}.J{n}.friction.bristle"),
            &mut f.bristle,
        );
        v.state(&|| format!("arm{arm}.J{n}.friction.speed"), &mut f.speed);
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.force_rate_filter"),
            a.force_rate.state_mut(),
        );
    }
    for j in 0..DOF {
        let n = j + 1;
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.rate_filter"),
            s.joint_rate[j].state_mut(),
        );
        visit_array(
            v,
            &|| format!("arm{arm}.J{n}.stroke_rate_filter"),
            s.stroke_rate[j].state_mut(),
        );
        for (k, chamber) in ["a", "b"].into_iter().enumerate() {
            visit_array(
                v,
                &|| format!("arm{arm}.J{n}.p_{chamber}_filter"),
                s.pressure[j][k].state_mut(),
            );
        }
    }
    for (b, filter) in s.required_rate.iter_mut().enumerate() {
        let n = b + 1;
        visit_bank(
            v,
            &|| format!("arm{arm}.B{n}.required_rate_filter"),
            filter.state_mut(),
        );
    }
}

/// Visits a bank of biquads' delays as `name[k]`: the first delay of every channel, then the
/// second.
fn visit_bank<const N: usize>(
    v: &mut dyn StateVisitor,
    name: &dyn Fn() -> String,
    z: &mut [SVector<f64, N>; 2],
) {
    for (d, delay) in z.iter_mut().enumerate() {
        for (c, x) in delay.iter_mut().enumerate() {
            let k = d * N + c;
            v.state(&|| format!("{}[{k}]", name()), x);
        }
    }
}

/// Visits the object controller's continuous states: θ̂_O and the two filtered internal
/// wrenches.
pub fn visit_object_controller(v: &mut dyn StateVisitor, s: &mut ObjectControllerState) {
    visit_array(v, &|| "theta_O".into(), s.estimate.as_mut_slice());
    visit_array(v, &|| "eta_filtered".into(), s.eta_filtered.as_mut_slice());
    visit_array(
        v,
        &|| "eta_desired_filtered".into(),
        s.eta_desired_filtered.as_mut_slice(),
    );
    visit_bank(v, &|| "rate_filter".into(), s.rate_filter.state_mut());
    if let Some(w) = &mut s.wrist {
        visit_array(v, &|| "wrist.twist".into(), w.twist.as_mut_slice());
        visit_array(v, &|| "wrist.regressor".into(), w.regressor.as_mut_slice());
        visit_array(v, &|| "wrist.wrench".into(), w.wrench.as_mut_slice());
    }
}

/// Why a snapshot could not be restored or rewritten.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    /// The snapshot is of another kind of run (a single-arm run's into a dual-arm one, or over
    /// another engine type), or of a run whose log has other channels or another length.
    OtherRun(&'static str),
    /// A vector of the wrong length for [`Snapshot::with_vector`].
    Length {
        /// The snapshot's entries.
        expected: usize,
        /// The vector's.
        got: usize,
    },
    /// The plant refused the vector's state (its field named).
    Plant(PlantError),
    /// Saved bits ([`Snapshot::bits`]) that cannot be read or written: of another run, or of a
    /// run that cannot be continued.
    Bits(String),
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::OtherRun(why) => write!(f, "snapshot: not of this run: {why}"),
            Self::Length { expected, got } => write!(
                f,
                "vector: must have the snapshot's {expected} entries (Snapshot.names), got {got}"
            ),
            Self::Plant(e) => write!(f, "vector: {e}"),
            Self::Bits(why) => write!(f, "saved state: {why}"),
        }
    }
}

impl std::error::Error for SnapshotError {}

/// A run frozen at a tick (the run minus its log's rows), as a snapshot holds it; its
/// bookkeeping, time and controller's name are the run's own ([`ClosedLoop`]).
pub(crate) trait Frozen: ClosedLoop + Sync + 'static {
    /// A copy (the log's rows are already gone).
    fn duplicate(&self) -> Box<dyn Frozen>;
    /// For the run's restore to find its own type.
    fn as_any(&self) -> &dyn Any;
    /// Visits its continuous states, the plant's then the controller's.
    fn states(&self, v: &mut dyn StateVisitor);
    /// Writes them in the order of [`Frozen::states`]; the plant takes a state only if one of
    /// its entries changed.
    fn set_states(&mut self, w: &mut Writer<'_>) -> Result<(), PlantError>;
    /// The dual-arm plant's state, whose entries lead the vector (`None` for a single arm).
    fn plant_state(&self) -> Option<PlantState>;
    /// Visits every value of the run its scenario does not give, as exact bits
    /// ([`Snapshot::bits`]), then has its parts compute again what follows from them.
    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), SnapshotError>;
}

/// Sets `run` to the one `snapshot` froze, which must be of its type (`other` names what else it
/// may be, for the error): every part of it from the copy `without_rows` makes, its log rewound
/// to the snapshot's tick. Nothing changes on an error.
pub(crate) fn restore_run<R: Frozen>(
    run: &mut R,
    snapshot: &Snapshot,
    other: &'static str,
    without_rows: fn(&R) -> R,
) -> Result<(), SnapshotError> {
    let frozen: &R = snapshot
        .run()
        .downcast_ref()
        .ok_or(SnapshotError::OtherRun(other))?;
    let mut record = std::mem::replace(run.record_mut(), frozen.record().without_rows());
    if let Err(e) = record.rewind(frozen.record()) {
        *run.record_mut() = record;
        return Err(e);
    }
    *run = without_rows(frozen);
    *run.record_mut() = record;
    Ok(())
}

/// Everything that decides a closed loop's future, taken at a tick (see the module's
/// documentation).
pub struct Snapshot {
    run: Box<dyn Frozen>,
}

impl Clone for Snapshot {
    fn clone(&self) -> Self {
        Self {
            run: self.run.duplicate(),
        }
    }
}

impl fmt::Debug for Snapshot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Snapshot")
            .field("controller", &self.run.controller_name())
            .field("tick", &self.tick())
            .finish_non_exhaustive()
    }
}

impl Snapshot {
    pub(crate) fn new(run: Box<dyn Frozen>) -> Self {
        Self { run }
    }

    pub(crate) fn run(&self) -> &dyn Any {
        self.run.as_any()
    }

    /// The ticks run when it was taken: the run restored from it runs tick `tick()` next.
    pub fn tick(&self) -> usize {
        self.run.record().log.ticks()
    }

    /// Simulated time when it was taken (s).
    pub fn time(&self) -> f64 {
        self.run.time()
    }

    /// The continuous states, SI units, in the order of [`Snapshot::names`].
    pub fn vector(&self) -> Vec<f64> {
        let mut v = Values(Vec::new());
        self.run.states(&mut v);
        v.0
    }

    /// The dual-arm plant's state (`None` for a single-arm run): the first entries of the
    /// vector, [`visit_plant_state`]'s.
    pub fn plant_state(&self) -> Option<PlantState> {
        self.run.plant_state()
    }

    /// One name per entry of [`Snapshot::vector`], unique (see the module's documentation).
    pub fn names(&self) -> Vec<String> {
        let mut v = Names(Vec::new());
        self.run.states(&mut v);
        v.0
    }

    /// What the snapshot holds beyond the vector, by name: its tick, time, controller, the log's
    /// counts, the failure it had stopped at, and the parts restored from the clone alone.
    pub fn discrete(&self) -> Vec<(&'static str, String)> {
        let r = self.run.record();
        let log = &r.log;
        vec![
            ("tick", self.tick().to_string()),
            ("time", self.time().to_string()),
            ("controller", self.run.controller_name().to_string()),
            ("log.every", log.every().to_string()),
            ("log.rows_kept_total", log.rows_kept_total().to_string()),
            ("total_ticks", r.ticks.to_string()),
            (
                "error",
                r.error
                    .as_ref()
                    .map_or_else(|| "none".to_string(), |e| format!("{e:?}")),
            ),
            ("cloned", NOT_IN_VECTOR.to_string()),
        ]
    }

    /// A copy with the continuous states `vector` (as [`Snapshot::vector`] orders them): the
    /// entries that differ from this snapshot's, bit for bit, are written; the plant takes its
    /// part mid-run ([`Environment::replace_state`](dualarm_plant::environment::Environment::replace_state):
    /// the time, the noise drawn and the faults' memory stay) when one of its entries differs.
    /// Checked: the length, and the plant's state (the error names the field).
    pub fn with_vector(&self, vector: &[f64]) -> Result<Snapshot, SnapshotError> {
        let expected = self.vector().len();
        if vector.len() != expected {
            return Err(SnapshotError::Length {
                expected,
                got: vector.len(),
            });
        }
        let mut run = self.run.duplicate();
        let mut w = Writer::new(vector);
        run.set_states(&mut w).map_err(SnapshotError::Plant)?;
        Ok(Snapshot { run })
    }
}

/// The parts of a snapshot held only in its clone.
const NOT_IN_VECTOR: &str = "whether each of the controller's filters has started, the IK's \
     residual, the noise generators, the faults' memory, the engine's caches (a rapier world's \
     solver and contact history), the time's count of periods, the metric accumulators, the \
     watch, the clearance watch";
