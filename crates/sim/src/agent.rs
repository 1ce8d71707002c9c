//! A learning agent's view of a dual-arm run (`dualarm.gym`): what it observes, what it is paid
//! and when its episode ends, one step of `ticks` control periods at a time.
//!
//! The observation is what a machine's controller has, read at the start of the next tick: the
//! encoders and their rates through the controllers' filtered derivative (the scenario's
//! `controller.filters.rate_cutoff_hz` and `damping`), the strokes, both chamber pressures per
//! actuator, the wrist wrenches, the supply pressure reading, the desired pose and twist of {O},
//! and {O}'s pose error from the forward kinematics of the measured angles
//! ([`observation_names`]). The truth (object
//! pose and twist, true grasp wrenches, η − η_opt from them, the true pose error) is apart
//! ([`truth_names`]): an agent is scored on it only through the termination bounds.
//!
//! The reward of a step is −(w_p‖e_p‖² + w_o‖e_o‖² + w_f‖η − η_opt‖² + w_u‖u − u_prev‖²) at its
//! end: e_p (m) and e_o (rad) the pose error from the measured angles, η − η_opt from the
//! measured wrist wrenches (N and N·m), u the valve commands the last tick applied and u_prev
//! those of the step before ([`Weights`]).

use crate::closed_loop::{ClosedLoop, ValveOverride};
use crate::error::ScenarioError;
use dualarm_model::DOF;

/// What an agent receives of a run after a step (or at its start).
#[derive(Clone, Debug, PartialEq)]
pub struct AgentView {
    /// The observation, named by [`observation_names`].
    pub observation: Vec<f64>,
    /// The truth, named by [`truth_names`].
    pub truth: Vec<f64>,
    /// The valve commands the last tick applied (after any override and the clip), arm by arm;
    /// zeros before the first tick.
    pub applied: [f64; 2 * DOF],
    /// η − η_opt from the measured wrist wrenches ({O} axes, N and N·m).
    pub measured_excess: [f64; 6],
}

/// Entries of the observation per arm and joint, in order.
const JOINT_ENTRIES: [&str; 5] = ["angle", "rate", "stroke", "p_a", "p_b"];
const XYZ: [&str; 3] = ["x", "y", "z"];
/// The supply pressure reading's name, after both arms' readings.
const SUPPLY: &str = "supply.pressure";
const WXYZ: [&str; 4] = ["w", "x", "y", "z"];

fn vector_names(out: &mut Vec<String>, name: &str, axes: &[&str]) {
    out.extend(axes.iter().map(|a| format!("{name}[{a}]")));
}

/// Each vector's entries' names, in order.
fn all_vector_names(out: &mut Vec<String>, vectors: &[(&str, &[&str])]) {
    for (name, axes) in vectors {
        vector_names(out, name, axes);
    }
}

/// The observation's names, in the snapshot's scheme: `arm1.J2.angle` (rad), `.rate` (rad/s,
/// filtered), `.stroke` (m or rad), `.p_a`, `.p_b` (Pa) per arm and joint; `arm1.wrist.force[x]`
/// (N) and `.moment[x]` (N·m), {Ti} axes; `supply.pressure` (Pa, absolute: the transducer's
/// reading, the FMUs' name); `desired.position[x]` (m), `desired.quaternion[w]`,
/// `desired.velocity[x]` (m/s), `desired.angular_velocity[x]` (rad/s), world axes;
/// `error.position[x]` (m) and `error.orientation[x]` (rad, a rotation vector): the desired pose
/// against {O} from the measured angles' kinematics.
pub fn observation_names() -> Vec<String> {
    let mut out = Vec::new();
    for arm in 1..=2 {
        for j in 1..=DOF {
            for e in JOINT_ENTRIES {
                out.push(format!("arm{arm}.J{j}.{e}"));
            }
        }
        vector_names(&mut out, &format!("arm{arm}.wrist.force"), &XYZ);
        vector_names(&mut out, &format!("arm{arm}.wrist.moment"), &XYZ);
    }
    out.push(SUPPLY.into());
    all_vector_names(
        &mut out,
        &[
            ("desired.position", &XYZ),
            ("desired.quaternion", &WXYZ),
            ("desired.velocity", &XYZ),
            ("desired.angular_velocity", &XYZ),
            ("error.position", &XYZ),
            ("error.orientation", &XYZ),
        ],
    );
    out
}

/// The truth's names: `object.position[x]` (m), `object.quaternion[w]`, `object.twist[vx]`
/// ({O} axes, m/s and rad/s), `arm1.grasp_wrench[fx]` ({Ti} axes, N and N·m),
/// `internal_excess[fx]` (η − η_opt, {O} axes), `true_error.position[x]` (m),
/// `true_error.orientation[x]` (rad).
pub fn truth_names() -> Vec<String> {
    let wrench = ["fx", "fy", "fz", "mx", "my", "mz"];
    let mut out = Vec::new();
    all_vector_names(
        &mut out,
        &[
            ("object.position", &XYZ),
            ("object.quaternion", &WXYZ),
            ("object.twist", &["vx", "vy", "vz", "wx", "wy", "wz"]),
            ("arm1.grasp_wrench", &wrench),
            ("arm2.grasp_wrench", &wrench),
            ("internal_excess", &wrench),
            ("true_error.position", &XYZ),
            ("true_error.orientation", &XYZ),
        ],
    );
    out
}

/// Where the truth's entries start: the internal excess's force and the true position error.
pub(crate) const TRUTH_INTERNAL_FORCE: usize = 3 + 4 + 6 + 12;
pub(crate) const TRUTH_POSITION_ERROR: usize = TRUTH_INTERNAL_FORCE + 6;
/// Where the observation's pose errors start.
const OBSERVATION_ERROR: usize = 2 * (DOF * JOINT_ENTRIES.len() + 6) + 1 + 3 + 4 + 3 + 3;

/// What the agent's actions are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ActionMode {
    /// Added to the controller's commands before the valves' clip, each clipped to ±`bound`
    /// first ([`ValveOverride::Offset`]).
    Residual {
        /// The largest residual (a valve command's full opening is 1).
        bound: f64,
    },
    /// The valve commands themselves, clipped to ±1 and held over the step
    /// ([`ValveOverride::Hold`]); the controller runs on unheard.
    Valves,
}

/// The reward's weights: −(w_p‖e_p‖² + w_o‖e_o‖² + w_f‖η − η_opt‖² + w_u‖u − u_prev‖²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// w_p (1/m²).
    pub position: f64,
    /// w_o (1/rad²).
    pub orientation: f64,
    /// w_f (1/N², the moments' entries in N·m counted alike).
    pub internal: f64,
    /// w_u (1 per squared valve command).
    pub command_change: f64,
}

/// The bounds past which an episode terminates, on the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Largest norm of {O}'s true position error (m).
    pub position_error: f64,
    /// Largest norm of the force part of the true η − η_opt (N).
    pub internal_force: f64,
}

/// How a step runs and is scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSpec {
    /// What the actions are.
    pub mode: ActionMode,
    /// Control periods per step.
    pub ticks: usize,
    /// The reward's weights.
    pub weights: Weights,
    /// The termination bounds.
    pub bounds: Bounds,
}

impl StepSpec {
    /// Checks the spec: an error names the field at fault.
    pub fn check(&self) -> Result<(), ScenarioError> {
        if self.ticks == 0 {
            return Err(ScenarioError::new("ticks_per_step", "must be at least 1"));
        }
        if let ActionMode::Residual { bound } = self.mode
            && !(bound.is_finite() && bound > 0.0)
        {
            return Err(ScenarioError::new(
                "residual_bound",
                format!("must be positive and finite, got {bound}"),
            ));
        }
        let w = &self.weights;
        for (field, x) in [
            ("reward_weights.position", w.position),
            ("reward_weights.orientation", w.orientation),
            ("reward_weights.internal", w.internal),
            ("reward_weights.command_change", w.command_change),
            ("max_position_error", self.bounds.position_error),
            ("max_internal_force", self.bounds.internal_force),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(ScenarioError::new(
                    field,
                    format!("must be non-negative and finite, got {x}"),
                ));
            }
        }
        Ok(())
    }

    /// The override an action becomes (checked: an error names `action`).
    pub fn valve_override(&self, action: &[f64]) -> Result<ValveOverride, ScenarioError> {
        if action.len() != 2 * DOF {
            return Err(ScenarioError::new(
                "action",
                format!(
                    "must have 14 entries (arm 1's J1 to J7, then arm 2's), got {}",
                    action.len()
                ),
            ));
        }
        if let Some(x) = action.iter().find(|x| !x.is_finite()) {
            return Err(ScenarioError::new(
                "action",
                format!("must be finite, got {x}"),
            ));
        }
        Ok(match self.mode {
            // clamp keeps an exact zero's sign and bits, so that it leaves the command untouched.
            ActionMode::Residual { bound } => {
                ValveOverride::Offset(action.iter().map(|a| a.clamp(-bound, bound)).collect())
            }
            ActionMode::Valves => ValveOverride::Hold(action.to_vec()),
        })
    }
}

/// One step's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The view after it.
    pub view: AgentView,
    /// The reward.
    pub reward: f64,
    /// ‖e_p‖², ‖e_o‖², ‖η − η_opt‖², ‖u − u_prev‖²: the reward's terms before their weights.
    pub terms: [f64; 4],
    /// Why the episode terminated (the run's failure, or a bound passed), if it did.
    pub terminated: Option<String>,
    /// Whether the scenario's duration has run (and the episode did not terminate).
    pub truncated: bool,
    /// Control periods run.
    pub ticks: usize,
}

fn norm2(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// The view of a run that gives one (a dual-arm run), or an error.
pub fn view(run: &dyn ClosedLoop) -> Result<AgentView, ScenarioError> {
    run.agent_view().ok_or_else(|| {
        ScenarioError::new(
            "controller.kind",
            "an agent's environment is a dual-arm run (pc, pc-adaptive, cmc)",
        )
    })
}

/// One step of `run`: the action applied over `spec.ticks` control periods, then the view,
/// the reward against the previous step's applied commands `previous`, and whether the episode
/// ended. A step of a run that has ended is refused (the error names `step`).
pub fn step(
    run: &mut dyn ClosedLoop,
    spec: &StepSpec,
    action: &[f64],
    previous: &[f64; 2 * DOF],
) -> Result<Step, ScenarioError> {
    let valves = spec.valve_override(action)?;
    if run.finished() || run.error().is_some() {
        return Err(ScenarioError::new(
            "step",
            "the episode has ended (terminated or truncated): reset it first",
        ));
    }
    run.set_valve_override(valves)?;
    let ticks = run.advance(spec.ticks);
    let view = view(run)?;
    let o = &view.observation;
    let change: Vec<f64> = view
        .applied
        .iter()
        .zip(previous)
        .map(|(u, p)| u - p)
        .collect();
    let terms = [
        norm2(&o[OBSERVATION_ERROR..OBSERVATION_ERROR + 3]),
        norm2(&o[OBSERVATION_ERROR + 3..OBSERVATION_ERROR + 6]),
        norm2(&view.measured_excess),
        norm2(&change),
    ];
    let w = &spec.weights;
    let reward = -(w.position * terms[0]
        + w.orientation * terms[1]
        + w.internal * terms[2]
        + w.command_change * terms[3]);
    let t = &view.truth;
    let position_error = norm2(&t[TRUTH_POSITION_ERROR..TRUTH_POSITION_ERROR + 3]).sqrt();
    let internal_force = norm2(&t[TRUTH_INTERNAL_FORCE..TRUTH_INTERNAL_FORCE + 3]).sqrt();
    let terminated = if let Some(e) = run.error() {
        Some(format!("the run stopped: {e}"))
    } else if !position_error.is_finite() || position_error > spec.bounds.position_error {
        Some(format!(
            "the object's position error {position_error:.4} m passed max_position_error ({} m)",
            spec.bounds.position_error
        ))
    } else if !internal_force.is_finite() || internal_force > spec.bounds.internal_force {
        Some(format!(
            "the internal force {internal_force:.1} N passed max_internal_force ({} N)",
            spec.bounds.internal_force
        ))
    } else {
        None
    };
    let truncated = terminated.is_none() && run.finished();
    Ok(Step {
        view,
        reward,
        terms,
        terminated,
        truncated,
        ticks,
    })
}

/// [`step`] for each run with its action and previous commands, the runs spread over
/// `threads` threads (at least one): each run's step is the one [`step`] takes alone, whatever
/// the threads.
pub fn step_many(
    runs: &mut [&mut Box<dyn ClosedLoop + Sync>],
    spec: &StepSpec,
    actions: &[&[f64]],
    previous: &[[f64; 2 * DOF]],
    threads: usize,
) -> Vec<Result<Step, ScenarioError>> {
    let n = runs.len();
    let per = n.div_ceil(threads.max(1)).max(1);
    let mut out: Vec<Option<Result<Step, ScenarioError>>> = (0..n).map(|_| None).collect();
    let step_chunk = |runs: &mut [&mut Box<dyn ClosedLoop + Sync>],
                      slots: &mut [Option<Result<Step, ScenarioError>>],
                      actions: &[&[f64]],
                      previous: &[[f64; 2 * DOF]]| {
        for (((run, slot), action), previous) in
            runs.iter_mut().zip(slots).zip(actions).zip(previous)
        {
            *slot = Some(step(&mut ***run, spec, action, previous));
        }
    };
    std::thread::scope(|scope| {
        let mut chunks = runs
            .chunks_mut(per)
            .zip(out.chunks_mut(per))
            .zip(actions.chunks(per).zip(previous.chunks(per)));
        // The calling thread steps the first chunk itself: a thread spawned on a busy machine
        // can wait milliseconds for a core, longer than a step.
        let first = chunks.next();
        for ((runs, slots), (actions, previous)) in chunks {
            scope.spawn(move || step_chunk(runs, slots, actions, previous));
        }
        if let Some(((runs, slots), (actions, previous))) = first {
            step_chunk(runs, slots, actions, previous);
        }
    });
    out.into_iter()
        .map(|s| s.expect("every run's slot is filled by its thread"))
        .collect()
}

/// The observation's rate filters, fed every tick with the encoders (a run's part, so that a
/// snapshot keeps it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RateFilters {
    filters: [[dualarm_vdc_core::filters::Biquad; DOF]; 2],
}

impl RateFilters {
    pub(crate) fn new(cutoff_hz: f64, damping: f64, dt: f64) -> Self {
        Self {
            filters: [[dualarm_vdc_core::filters::Biquad::derivative(cutoff_hz, damping, dt); DOF];
                2],
        }
    }

    /// Takes in the encoders of one tick.
    pub(crate) fn feed(&mut self, q: &[dualarm_model::JointVector; 2]) {
        for (f, q) in self.filters.iter_mut().zip(q) {
            for (f, q) in f.iter_mut().zip(q.iter()) {
                f.step(*q);
            }
        }
    }

    /// The rates the filters would give for the encoders `q` of the next tick, unchanged.
    pub(crate) fn peek(&self, q: &[dualarm_model::JointVector; 2]) -> [[f64; DOF]; 2] {
        let mut f = self.filters;
        std::array::from_fn(|i| std::array::from_fn(|j| f[i][j].step(q[i][j])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(mode: ActionMode) -> StepSpec {
        StepSpec {
            mode,
            ticks: 10,
            weights: Weights {
                position: 1.0,
                orientation: 1.0,
                internal: 1.0,
                command_change: 1.0,
            },
            bounds: Bounds {
                position_error: 1.0,
                internal_force: 1.0,
            },
        }
    }

    #[test]
    fn the_names_match_the_offsets_the_reward_reads() {
        let o = observation_names();
        assert_eq!(o[2 * (DOF * JOINT_ENTRIES.len() + 6)], SUPPLY);
        assert_eq!(o[OBSERVATION_ERROR], "error.position[x]");
        assert_eq!(o[OBSERVATION_ERROR + 5], "error.orientation[z]");
        assert_eq!(o.len(), OBSERVATION_ERROR + 6);
        let t = truth_names();
        assert_eq!(t[TRUTH_INTERNAL_FORCE], "internal_excess[fx]");
        assert_eq!(t[TRUTH_POSITION_ERROR], "true_error.position[x]");
    }

    #[test]
    fn a_residual_is_clipped_to_its_bound_and_keeps_a_zero_bit_for_bit() {
        let s = spec(ActionMode::Residual { bound: 0.2 });
        let mut a = vec![0.0; 14];
        a[0] = 0.5;
        a[1] = -0.0;
        a[2] = -0.1;
        let ValveOverride::Offset(d) = s.valve_override(&a).unwrap() else {
            panic!("a residual is an offset");
        };
        assert_eq!(d[0], 0.2);
        assert_eq!(d[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(d[2], -0.1);
    }

    #[test]
    fn a_bad_action_or_spec_is_refused_naming_the_field() {
        let s = spec(ActionMode::Valves);
        assert_eq!(s.valve_override(&[0.0; 13]).unwrap_err().key, "action");
        assert_eq!(s.valve_override(&[f64::NAN; 14]).unwrap_err().key, "action");
        let bad = StepSpec {
            mode: ActionMode::Residual { bound: 0.0 },
            ..s
        };
        assert_eq!(bad.check().unwrap_err().key, "residual_bound");
        let bad = StepSpec { ticks: 0, ..s };
        assert_eq!(bad.check().unwrap_err().key, "ticks_per_step");
    }
}
