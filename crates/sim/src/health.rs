//! The loop's watch over the machine: a run that goes wrong says when, where and why.
//!
//! After every tick the watch reads the environment's truth. What makes the rest of a run
//! meaningless stops it with a [`RunError`] naming the time, the arm, the joint, the quantity and
//! its value: a plant failure, a non-finite valve command, or a rigid grasp whose closure has
//! drifted beyond [`CLOSURE_TOLERANCE`]. What a run survives but a reader must know becomes a
//! warning, with its first occurrence: a chamber pressure outside [cavitation, relief +
//! [`RELIEF_MARGIN`]], an actuator resting on an end stop for longer than [`END_STOP_DWELL`].

use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64, visit_option};
use dualarm_model::machine::ArmSetup;
use dualarm_model::spatial::rotation_vector;
use dualarm_model::{DOF, Pose};
use dualarm_plant::error::PlantError;
use dualarm_plant::state::ArmState;

/// How far a rigid grasp's flange may sit from its grasp frame on the object (m, and rad): the
/// exact engine holds it to about 1e-12; a drift this large means the closure has failed.
pub const CLOSURE_TOLERANCE: f64 = 1e-5;

/// How often the closure is checked (ticks): it drifts slowly, and each check costs a forward
/// kinematics per arm.
const CLOSURE_EVERY: usize = 10;

/// How far above its relief valve's cracking pressure a chamber may go (a share of it) before a
/// run warns: the relief valve opens over a band, so a little above cracking is normal.
pub const RELIEF_MARGIN: f64 = 0.1;

/// How long an actuator may rest on an end stop before a run warns (s).
pub const END_STOP_DWELL: f64 = 0.2;

/// Why a run stopped early, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    /// Simulated time of the tick at which it happened (s).
    pub time: f64,
    /// The arm at fault (0 = arm 1, the left), when one is.
    pub arm: Option<usize>,
    /// The joint at fault (0-based), when one is.
    pub joint: Option<usize>,
    /// What went wrong: `plant state`, `closure`, `valve_commands_unsaturated`, ...
    pub quantity: &'static str,
    /// Its value (NaN where it has none).
    pub value: f64,
    /// The sentence a user reads.
    pub reason: String,
}

impl RunError {
    /// A plant failure at `time`.
    pub fn plant(time: f64, e: PlantError) -> Self {
        let quantity = match e {
            PlantError::SingularClosure => "closure",
            PlantError::NonFinite => "plant state",
            PlantError::InvalidInput { field, .. } => field,
        };
        Self {
            time,
            arm: None,
            joint: None,
            quantity,
            value: f64::NAN,
            reason: match e {
                // The commonest cause in practice: a stiff mode (a compliant grasp's springs, an
                // end stop, cavitation) beyond the fixed RK4 step's stability.
                PlantError::NonFinite => format!(
                    "{e}: a mode too stiff for the integrator step, most likely (try a smaller \
                     plant.integrator_step)"
                ),
                _ => e.to_string(),
            },
        }
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.reason)
    }
}

impl std::error::Error for RunError {}

/// The loop's own check of what the controller hands the valves: a non-finite command (before
/// the clip, which would hide an infinite one) stops the run, naming the arm and joint.
pub fn finite_commands(time: f64, arm: usize, unsaturated: &[f64]) -> Result<(), RunError> {
    match unsaturated.iter().position(|u| !u.is_finite()) {
        None => Ok(()),
        Some(j) => Err(RunError {
            time,
            arm: Some(arm),
            joint: Some(j),
            quantity: "valve_commands_unsaturated",
            value: unsaturated[j],
            reason: format!(
                "valve_commands_unsaturated: must be finite: the controller's command for arm {} \
                 J{} overflowed to {} (a gain or an estimate too large?)",
                arm + 1,
                j + 1,
                unsaturated[j]
            ),
        }),
    }
}

/// The first time something happened, where, and how often it did since.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Occurrence {
    time: f64,
    arm: usize,
    joint: usize,
    quantity: &'static str,
    value: f64,
    ticks: usize,
}

/// What an [`Occurrence`] can be of.
const OCCURRENCE_QUANTITIES: [&str; 3] = ["p_a", "p_b", "stroke"];

/// The watch over one run's arms (and, for a dual-arm run with a rigid grasp, its closure).
#[derive(Clone, Debug)]
pub struct Watch {
    arms: Vec<ArmSetup>,
    /// {Ti} in {O} of each arm, when the grasp is rigid (the closure is checked).
    grasp: Option<[Pose; 2]>,
    dt: f64,
    ticks: usize,
    /// Consecutive ticks each actuator has rested on an end stop.
    resting: Vec<[usize; DOF]>,
    pressure: Option<Occurrence>,
    end_stop: Option<Occurrence>,
}

impl Watch {
    /// A watch over `arms` ticking every `dt` s; `grasp` ({T1}, {T2} in {O}) when the object is
    /// welded to the flanges, so that the closure is watched too.
    pub fn new(arms: Vec<ArmSetup>, grasp: Option<[Pose; 2]>, dt: f64) -> Self {
        let n = arms.len();
        Self {
            arms,
            grasp,
            dt,
            ticks: 0,
            resting: vec![[0; DOF]; n],
            pressure: None,
            end_stop: None,
        }
    }

    /// Visits what it has seen as exact bits ([`crate::snapshot::Snapshot::bits`]).
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        visit_count(v, &|| "watch.ticks".into(), &mut self.ticks);
        for (i, arm) in self.resting.iter_mut().enumerate() {
            for (j, n) in arm.iter_mut().enumerate() {
                visit_count(v, &|| format!("watch.arm{}.J{}.resting", i + 1, j + 1), n);
            }
        }
        for (name, slot) in [
            ("watch.pressure", &mut self.pressure),
            ("watch.end_stop", &mut self.end_stop),
        ] {
            visit_option(v, &|| name.into(), slot, |v, o| {
                let field = |f: &'static str| move || format!("{name}.{f}");
                visit_f64(v, &field("time"), &mut o.time);
                visit_count(v, &field("arm"), &mut o.arm);
                visit_count(v, &field("joint"), &mut o.joint);
                // The quantity as its index among those the watch notes.
                let mut k = OCCURRENCE_QUANTITIES
                    .iter()
                    .position(|q| *q == o.quantity)
                    .unwrap_or(0);
                visit_count(v, &field("quantity"), &mut k);
                o.quantity = OCCURRENCE_QUANTITIES.get(k).copied().unwrap_or("unknown");
                visit_f64(v, &field("value"), &mut o.value);
                visit_count(v, &field("ticks"), &mut o.ticks);
            });
        }
    }

    /// Checks one tick's truth at `time`: `states` of the arms, `object` the pose of {O} (for a
    /// dual-arm run). Allocates nothing unless it stops the run.
    pub fn check(
        &mut self,
        time: f64,
        states: &[ArmState],
        object: Option<&Pose>,
    ) -> Result<(), RunError> {
        for (i, (setup, state)) in self.arms.iter().zip(states).enumerate() {
            for (j, actuator) in setup.actuators.iter().enumerate() {
                let chambers = &actuator.model.chambers;
                let low = chambers.fluid.cavitation_pressure;
                let high = chambers.relief.pressure * (1.0 + RELIEF_MARGIN);
                let a = &state.actuators[j];
                for (quantity, p) in [("p_a", a.pa), ("p_b", a.pb)] {
                    if !(low..=high).contains(&p) {
                        note(&mut self.pressure, time, i, j, quantity, p);
                    }
                }
                let (x, _, _) = setup.stroke(j, state.q[j], state.qd[j]);
                let resting = &mut self.resting[i][j];
                if x <= 0.0 || x >= chambers.stroke {
                    *resting += 1;
                    if *resting as f64 * self.dt > END_STOP_DWELL {
                        note(&mut self.end_stop, time, i, j, "stroke", x);
                    }
                } else {
                    *resting = 0;
                }
            }
        }
        self.ticks += 1;
        if let (Some(grasp), Some(object)) = (&self.grasp, object)
            && self.ticks.is_multiple_of(CLOSURE_EVERY)
        {
            self.check_closure(time, states, grasp, object)?;
        }
        Ok(())
    }

    fn check_closure(
        &self,
        time: f64,
        states: &[ArmState],
        grasp: &[Pose; 2],
        object: &Pose,
    ) -> Result<(), RunError> {
        for (i, (setup, state)) in self.arms.iter().zip(states).enumerate() {
            let flange = setup.model.flange_pose(&state.q);
            let target = object.compose(&grasp[i]);
            let distance = (flange.translation - target.translation).norm();
            let angle = rotation_vector(&(target.rotation.inverse() * flange.rotation)).norm();
            let drift = distance.max(angle);
            if drift.is_nan() || drift > CLOSURE_TOLERANCE {
                return Err(RunError {
                    time,
                    arm: Some(i),
                    joint: None,
                    quantity: "closure",
                    value: drift,
                    reason: format!(
                        "the rigid grasp of arm {} drifted: its flange is {distance:.3e} m and \
                         {angle:.3e} rad from {{T{}}} (tolerance {CLOSURE_TOLERANCE:e}): the \
                         engine no longer holds the closure",
                        i + 1,
                        i + 1
                    ),
                });
            }
        }
        Ok(())
    }

    /// What the watch saw without stopping the run, one sentence each.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(o) = self.pressure {
            out.push(format!(
                "a chamber pressure left [cavitation, relief + {:.0} %]: first {} of arm {} J{} \
                 at t = {:.3} s ({:.2} bar), {} chamber-ticks in all",
                100.0 * RELIEF_MARGIN,
                o.quantity,
                o.arm + 1,
                o.joint + 1,
                o.time,
                o.value / 1e5,
                o.ticks
            ));
        }
        if let Some(o) = self.end_stop {
            out.push(format!(
                "an actuator rested on its end stop for more than {END_STOP_DWELL} s: first arm {} \
                 J{} from t = {:.3} s (stroke {:.4}), {} actuator-ticks beyond the dwell in all",
                o.arm + 1,
                o.joint + 1,
                o.time - END_STOP_DWELL,
                o.value,
                o.ticks
            ));
        }
        out
    }
}

/// Records the first occurrence, and counts the others.
fn note(
    slot: &mut Option<Occurrence>,
    time: f64,
    arm: usize,
    joint: usize,
    quantity: &'static str,
    value: f64,
) {
    match slot {
        Some(o) => o.ticks += 1,
        None => {
            *slot = Some(Occurrence {
                time,
                arm,
                joint,
                quantity,
                value,
                ticks: 1,
            })
        }
    }
}
