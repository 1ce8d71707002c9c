//! The closed loop linearised about a point of a run: the discrete-time state matrix A of one
//! control period, by central differences on the snapshot vector ([`crate::snapshot`]).
//!
//! The run is advanced to the tick nearest `at`, its snapshot s0 taken, and each continuous
//! state i perturbed by ±h_i in a copy (`s0.with_vector`); a run restored from the copy runs one
//! tick, and column i of A is the difference of the two vectors read after it over 2 h_i. The
//! vector holds every continuous state of the loop, the controller's filters' delays among them;
//! what is outside it ([`crate::snapshot::Snapshot::discrete`]: counters, generators, flags) is
//! restored from s0 unperturbed.
//!
//! The same differences give the rest of the model:
//!
//! - B, the valve commands' columns: each command offset by ±h_u before the clip
//!   ([`ValveOverride::Offset`]), h_u = `relative_step` (a command's full opening is 1).
//! - C, the outputs of the tick that starts from x (its log row): the object's position error
//!   (m) and orientation error (rad), and the internal force and moment beyond the
//!   minimum-contact share (η − η_opt, N and N·m): [`OUTPUTS`].
//! - G, the closure: the 24 constraints the welds keep (each flange's pose error against its
//!   grasp frame and its rate, [`dualarm_plant::dynamics::derivative`]'s outputs) against the
//!   plant's entries. The plant's state is redundant: its modes that violate G are the Baumgarte
//!   terms' decay, not the machine's ([`LinearModel::closure`]).
//! - Kinks: a map that is not differentiable within a step (friction at zero speed, the valve's
//!   clip, an estimate on its projection bound) shows as one-sided slopes that disagree; each
//!   column's disagreement is measured against the unperturbed tick and the columns beyond
//!   [`KINK`] are listed ([`LinearModel::kinks`]), with every valve whose command is clipped at
//!   the point. Central differences average the two slopes there.
//!
//! `kind = "none"` ([`ENVIRONMENT_ALONE`]) linearises the environment alone: the scenario's
//! controller runs to the point, its commands there are held ([`ValveOverride::Hold`]), and the
//! vector is the plant's entries.
//!
//! # The steps
//!
//! h_i = `relative_step` × the typical size of state i, chosen from its name
//! ([`typical_size`]); a controller's adapted estimates take max(|x0_i|, their size). The
//! sizes:
//!
//! | names ending in | size | unit |
//! |---|---|---|
//! | `.angle`, `.q_d`, `object.rotation[·]` | 1 | rad |
//! | `.rate`, `.qd_d`, `object.angular_velocity[·]` | 1 | rad/s |
//! | `.p_a`, `.p_b` | 1e7 | Pa |
//! | `.spool`, `.spool_reference` | 1 | normalised spool stroke |
//! | `.spool_rate` | 100 | 1/s (a spool's bandwidth times its stroke) |
//! | `.friction.bristle` | 1e-4 | m or rad (about the bristles' saturated deflection) |
//! | `.friction.speed` | 0.1 | m/s or rad/s (a stroke's speed) |
//! | `object.position[·]` | 1 | m |
//! | `object.velocity[·]` | 1 | m/s |
//! | `.theta[k]`, `.theta_f[k]`, `.theta_c[k]`, `.theta_v[k]`, `theta_O[k]` | max(\|x0\|, 1) | the estimate's unit |
//! | `eta_filtered[k]`, `eta_desired_filtered[k]` | max(\|x0\|, 100) | N or N·m |
//! | `.p_a_filter[k]`, `.p_b_filter[k]` | max(\|x0\|, 1e7) | Pa (a pressure low-pass's delays) |
//! | `.force_rate_filter[k]` | max(\|x0\|, 1e4) | N (a force's filtered derivative's delays) |
//! | `.rate_filter[k]`, `.stroke_rate_filter[k]`, `.required_rate_filter[k]` | max(\|x0\|, 1) | the input's unit times the filter's gain |
//! | anything else | max(\|x0\|, 1) | |
//!
//! Linearising builds its own runs from the [`Setup`] and leaves no trace on any other.

use crate::closed_loop::{self, ClosedLoop, ValveOverride};
use crate::error::ScenarioError;
use crate::setup::Setup;
use crate::snapshot::{Snapshot, Writer, visit_plant_state};
use dualarm_model::DOF;
use dualarm_plant::dynamics::derivative;
use std::time::Instant;

/// The controller name that linearises the environment alone, its commands held.
pub const ENVIRONMENT_ALONE: &str = "none";

/// One-sided slopes of a column that disagree by more than this share of their mean (in the
/// typical sizes' units) mark a kink: a smooth map's disagree by about the relative step.
pub const KINK: f64 = 1e-3;

/// One of C's groups of outputs: three entries of a log channel, from `first` on, times `factor`
/// (to SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// The log channel.
    pub channel: &'static str,
    /// Its first entry taken.
    pub first: usize,
    /// The factor to SI units.
    pub factor: f64,
    /// The three outputs' names.
    pub names: [&'static str; 3],
}

/// C's outputs.
pub const OUTPUTS: [Output; 4] = [
    Output {
        channel: "position_error",
        first: 0,
        factor: 1.0,
        names: [
            "position_error[x]",
            "position_error[y]",
            "position_error[z]",
        ],
    },
    Output {
        channel: "orientation_error_deg",
        first: 0,
        factor: std::f64::consts::PI / 180.0,
        names: [
            "orientation_error[x]",
            "orientation_error[y]",
            "orientation_error[z]",
        ],
    },
    Output {
        channel: "internal_wrench_excess",
        first: 0,
        factor: 1.0,
        names: [
            "internal_force[x]",
            "internal_force[y]",
            "internal_force[z]",
        ],
    },
    Output {
        channel: "internal_wrench_excess",
        first: 3,
        factor: 1.0,
        names: [
            "internal_moment[x]",
            "internal_moment[y]",
            "internal_moment[z]",
        ],
    },
];

/// How [`linearize`] differentiates.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearizeOptions {
    /// Each state's step as a fraction of its typical size (the module's table), and each valve
    /// command's step.
    pub relative_step: f64,
    /// Threads differentiating columns in parallel, each with a run of its own.
    pub threads: usize,
}

impl Default for LinearizeOptions {
    fn default() -> Self {
        Self {
            relative_step: 1e-6,
            threads: 2,
        }
    }
}

/// A state or input where the map is not differentiable at the point.
#[derive(Clone, Debug, PartialEq)]
pub struct Kink {
    /// The state's name ([`Snapshot::names`]) or the input's ([`LinearModel::inputs`]).
    pub name: String,
    /// What kinks there: `"one-sided slopes differ"` or `"valve command clipped"`.
    pub why: &'static str,
    /// The one-sided slopes' disagreement as a share of their mean ([`KINK`]); 1 for a clip.
    pub asymmetry: f64,
}

/// The discrete-time linear model of one control period about a snapshot, SI units:
/// x(k+1) − x0' ≈ A (x(k) − x0) + B Δu(k) and y(k) − y0 ≈ C (x(k) − x0).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// The states, as [`Snapshot::names`] (the plant's entries alone for
    /// [`ENVIRONMENT_ALONE`]).
    pub names: Vec<String>,
    /// A, n × n, row-major: `a[r * n + c]` is ∂x_r(k+1)/∂x_c(k).
    pub a: Vec<f64>,
    /// The number of states.
    pub n: usize,
    /// The valve commands, arm by arm (`arm1.J2.valve`).
    pub inputs: Vec<String>,
    /// B, n × m, row-major: ∂x(k+1)/∂u(k).
    pub b: Vec<f64>,
    /// The outputs ([`OUTPUTS`] whose channels the run logs: all of them for two arms, the
    /// errors alone for one).
    pub outputs: Vec<String>,
    /// C, p × n, row-major: ∂y(k)/∂x(k).
    pub c: Vec<f64>,
    /// The closure's constraints (`arm1.closure[x]`, …, `arm2.closure_rate[rz]`): none for a
    /// single arm.
    pub constraints: Vec<String>,
    /// G, 24 × n, row-major: the constraints' Jacobian (zero in the controller's columns).
    pub closure: Vec<f64>,
    /// Where the map kinks at the point.
    pub kinks: Vec<Kink>,
    /// The control period A spans (s).
    pub period: f64,
    /// The time of the snapshot linearised about (s): the tick nearest the requested time.
    pub at: f64,
    /// The controller's registry name, or [`ENVIRONMENT_ALONE`].
    pub controller: String,
    /// The state linearised about, x0.
    pub x0: Vec<f64>,
    /// Each state's step h_i.
    pub steps: Vec<f64>,
    /// The valve commands at the point, u0 (what the valves receive).
    pub u0: Vec<f64>,
    /// Wall-clock time the linearisation took (s), the run up to `at` included.
    pub wall_s: f64,
}

/// The typical size of the state `name` whose value at the point is `x0` (the module's table).
pub fn typical_size(name: &str, x0: f64) -> f64 {
    let fixed: &[(&str, f64)] = &[
        (".angle", 1.0),
        (".q_d", 1.0),
        (".rate", 1.0),
        (".qd_d", 1.0),
        (".p_a", 1e7),
        (".p_b", 1e7),
        (".spool", 1.0),
        (".spool_reference", 1.0),
        (".spool_rate", 100.0),
        (".friction.bristle", 1e-4),
        (".friction.speed", 0.1),
    ];
    if let Some((_, size)) = fixed.iter().find(|(end, _)| name.ends_with(end)) {
        return *size;
    }
    if name.starts_with("object.") {
        // Position in m, rotation in rad, velocities in m/s and rad/s: all of order one.
        return 1.0;
    }
    let base = name.rsplit('.').next().unwrap_or(name);
    let floors: &[(&str, f64)] = &[
        ("eta_", 100.0),
        ("p_a_filter", 1e7),
        ("p_b_filter", 1e7),
        ("force_rate_filter", 1e4),
    ];
    let floor = floors
        .iter()
        .find(|(start, _)| base.starts_with(start))
        .map_or(1.0, |(_, floor)| *floor);
    x0.abs().max(floor)
}

/// The loop of `setup` under `kind` (the scenario's controller when `None`, the environment
/// alone for [`ENVIRONMENT_ALONE`]), linearised about its snapshot at the tick nearest `at` (s):
/// see the module's documentation. An error names `at` when that tick is not followed by one
/// more within the duration or the run stops before it, and the state whose perturbed tick
/// failed.
pub fn linearize(
    setup: &Setup,
    kind: Option<&str>,
    at: f64,
    options: &LinearizeOptions,
) -> Result<LinearModel, ScenarioError> {
    let begin = Instant::now();
    let period = setup.plant().settings.control_period;
    if !(options.relative_step.is_finite() && options.relative_step > 0.0) {
        return Err(ScenarioError::new(
            "relative_step",
            format!("must be positive, got {}", options.relative_step),
        ));
    }
    let alone = kind == Some(ENVIRONMENT_ALONE);
    let kind = if alone { None } else { kind };
    let mut run = closed_loop::run(setup, kind)?;
    let total = run.total_ticks();
    let tick = (at / period).round();
    if !(at.is_finite() && tick >= 0.0 && (tick as usize) < total) {
        return Err(ScenarioError::new(
            "at",
            format!(
                "must be a time within the run, before its last period: 0 to {} s, got {at} s",
                (total - 1) as f64 * period
            ),
        ));
    }
    let tick = tick as usize;
    run.advance(tick);
    if run.log().ticks() < tick {
        let why = run.error().map_or_else(String::new, |e| format!(": {e}"));
        return Err(ScenarioError::new(
            "at",
            format!(
                "the run stopped at {} s, before {at} s{why}",
                run.log().ticks() as f64 * period
            ),
        ));
    }
    let s0 = run.snapshot();
    let controller = run.controller_name();
    let (u0, unsaturated) = commands_at(&mut *run, &s0)?;
    let full = s0.vector();
    let all_names = s0.names();
    // The plant's entries lead the vector; the controller's carry its name.
    let prefix = format!("{controller}.");
    let plant = all_names
        .iter()
        .take_while(|n| !n.starts_with(&prefix))
        .count();
    let n = if alone { plant } else { full.len() };
    let names = all_names[..n].to_vec();
    let x0 = full[..n].to_vec();
    let sizes: Vec<f64> = names
        .iter()
        .zip(&x0)
        .map(|(name, &x)| typical_size(name, x))
        .collect();
    let steps: Vec<f64> = sizes.iter().map(|s| options.relative_step * s).collect();
    let held = |offset: &[f64]| {
        if alone {
            ValveOverride::Hold(u0.iter().zip(offset).map(|(u, d)| u + d).collect())
        } else {
            ValveOverride::Offset(offset.to_vec())
        }
    };
    let no_offset = vec![0.0; u0.len()];
    // One tick from s0 with the first n entries set to x and the valves offset: the vector
    // after it, then the tick's outputs.
    let tick_from = |run: &mut Box<dyn ClosedLoop + Sync>,
                     x: &[f64],
                     offset: &[f64]|
     -> Result<Vec<f64>, String> {
        let mut v = full.clone();
        v[..n].copy_from_slice(x);
        let start = s0.with_vector(&v).map_err(|e| e.to_string())?;
        run.restore(&start).map_err(|e| e.to_string())?;
        run.set_valve_override(held(offset))
            .map_err(|e| e.to_string())?;
        let rows = run.log().rows();
        if run.advance(1) != 1 {
            let why = run
                .error()
                .map_or_else(|| "the run ended".to_string(), |e| e.to_string());
            return Err(format!("the perturbed tick failed: {why}"));
        }
        let mut out = run.snapshot().vector();
        out.truncate(n);
        if run.log().rows() > rows {
            out.extend(outputs(run.log(), rows));
        }
        Ok(out)
    };
    let worker = || closed_loop::run(setup, kind).map_err(|e| e.to_string());
    let at_error = |what: &str| {
        let what = what.to_string();
        move |(i, why): (usize, String)| ScenarioError::new("at", format!("{what} {i}: {why}"))
    };
    let f0 = tick_from(
        &mut worker().map_err(|e| ScenarioError::new("at", e))?,
        &x0,
        &no_offset,
    )
    .map_err(|why| ScenarioError::new("at", why))?;
    let p = f0.len() - n;
    let weights: Vec<f64> = sizes
        .iter()
        .map(|s| 1.0 / s)
        .chain(std::iter::repeat_n(1.0, p))
        .collect();
    let states = differences(
        &x0,
        &steps,
        options.threads,
        worker,
        |run, x| tick_from(run, x, &no_offset),
        Some((&f0, &weights)),
    )
    .map_err(|(i, why)| ScenarioError::new("at", format!("{}: {why}", names[i])))?;
    let input_steps = vec![options.relative_step; u0.len()];
    let inputs = differences(
        &no_offset,
        &input_steps,
        options.threads,
        worker,
        |run, u| tick_from(run, &x0, u),
        Some((&f0, &weights)),
    )
    .map_err(at_error("valve command"))?;
    let m = u0.len();
    let input_names: Vec<String> = (0..m)
        .map(|k| format!("arm{}.J{}.valve", k / DOF + 1, k % DOF + 1))
        .collect();
    let (a, c) = states.jacobian.split_at(n * n);
    let b: Vec<f64> = inputs.jacobian[..n * m].to_vec();
    let mut kinks: Vec<Kink> = names
        .iter()
        .chain(&input_names)
        .zip(states.asymmetry.iter().chain(&inputs.asymmetry))
        .filter(|(_, a)| **a > KINK)
        .map(|(name, &asymmetry)| Kink {
            name: name.clone(),
            why: "one-sided slopes differ",
            asymmetry,
        })
        .collect();
    kinks.extend(
        input_names
            .iter()
            .zip(&unsaturated)
            .filter(|(_, u)| u.abs() > 1.0)
            .map(|(name, _)| Kink {
                name: name.clone(),
                why: "valve command clipped",
                asymmetry: 1.0,
            }),
    );
    let (constraints, closure) = closure_jacobian(setup, &s0, &full[..plant], n, &steps)?;
    // The outputs the run logs (a single arm logs no internal wrench), whose values close f0.
    let output_names: Vec<String> = OUTPUTS
        .iter()
        .filter(|o| p > 0 && run.log().find(o.channel).is_some())
        .flat_map(|o| o.names.iter().map(|s| s.to_string()))
        .collect();
    debug_assert_eq!(output_names.len(), p);
    Ok(LinearModel {
        names,
        a: a.to_vec(),
        n,
        inputs: input_names,
        b,
        outputs: output_names,
        c: c.to_vec(),
        constraints,
        closure,
        kinks,
        period,
        at: s0.time(),
        controller: if alone {
            ENVIRONMENT_ALONE.to_string()
        } else {
            controller.to_string()
        },
        x0,
        steps,
        u0,
        wall_s: begin.elapsed().as_secs_f64(),
    })
}

/// The valve commands the tick from `s0` gives the valves, and the controller's before the clip
/// (the run is left one tick on).
fn commands_at(
    run: &mut dyn ClosedLoop,
    s0: &Snapshot,
) -> Result<(Vec<f64>, Vec<f64>), ScenarioError> {
    let rows = run.log().rows();
    if run.advance(1) != 1 || run.log().rows() == rows {
        return Err(ScenarioError::new(
            "at",
            "the tick at it must run and be logged (log.every = 1)",
        ));
    }
    let row = |name| run.log().row_by_name(name, rows).map(<[f64]>::to_vec);
    let commands = row("valve_commands").zip(row("valve_commands_unsaturated"));
    run.restore(s0)
        .map_err(|e| ScenarioError::new("at", e.to_string()))?;
    commands.ok_or_else(|| ScenarioError::new("at", "the run logs no valve commands"))
}

/// [`OUTPUTS`] of log row `row`, in SI units, those of the channels the run logs.
fn outputs(log: &crate::log::Log, row: usize) -> Vec<f64> {
    OUTPUTS
        .iter()
        .filter_map(|o| {
            let values = log.row_by_name(o.channel, row)?.get(o.first..o.first + 3)?;
            Some(values.iter().map(move |v| v * o.factor))
        })
        .flatten()
        .collect()
}

/// The closure's constraints and their Jacobian G (24 × n, zero beyond the plant's entries
/// `x0`) about the plant's state in `s0`; none for a single arm.
fn closure_jacobian(
    setup: &Setup,
    s0: &Snapshot,
    x0: &[f64],
    n: usize,
    steps: &[f64],
) -> Result<(Vec<String>, Vec<f64>), ScenarioError> {
    let Some(state) = s0.plant_state() else {
        return Ok((Vec::new(), Vec::new()));
    };
    let plant = x0.len();
    let model = setup.plant();
    let errors = |(): &mut (), x: &[f64]| -> Result<Vec<f64>, String> {
        let mut s = state;
        visit_plant_state(&mut Writer::new(x), &mut s);
        let (_, out) =
            derivative(model, &s.to_vector(), &[[0.0; DOF]; 2], true).map_err(|e| e.to_string())?;
        Ok(out
            .closure_error
            .iter()
            .chain(&out.closure_rate_error)
            .flat_map(|e| e.iter().copied())
            .collect())
    };
    let g = central_differences(x0, &steps[..plant], 1, || Ok(()), errors)
        .map_err(|(i, why)| ScenarioError::new("at", format!("closure, entry {i}: {why}")))?;
    let rows = g.len() / plant;
    let mut closure = vec![0.0; rows * n];
    for r in 0..rows {
        closure[r * n..r * n + plant].copy_from_slice(&g[r * plant..(r + 1) * plant]);
    }
    let mut constraints = Vec::with_capacity(rows);
    for kind in ["closure", "closure_rate"] {
        for arm in 1..=2 {
            for axis in ["x", "y", "z", "rx", "ry", "rz"] {
                constraints.push(format!("arm{arm}.{kind}[{axis}]"));
            }
        }
    }
    Ok((constraints, closure))
}

/// The Jacobian of `f` at `x0` by central differences with the steps `steps`, row-major (m × n
/// for an `f` of m outputs): column i is (f(x0 + h_i e_i) − f(x0 − h_i e_i)) over the step
/// actually taken (rounding makes it differ from 2 h_i in the last bits). Columns go to
/// `threads` threads, each evaluating `f` with a worker of its own that `worker` makes (a run to
/// restore and advance). An error names the column whose evaluation failed (or, for a worker
/// that could not be made, its thread's first column).
pub fn central_differences<W, E: Send>(
    x0: &[f64],
    steps: &[f64],
    threads: usize,
    worker: impl Fn() -> Result<W, E> + Sync,
    f: impl Fn(&mut W, &[f64]) -> Result<Vec<f64>, E> + Sync,
) -> Result<Vec<f64>, (usize, E)> {
    differences(x0, steps, threads, worker, f, None).map(|d| d.jacobian)
}

/// Central differences, and how far each column's one-sided slopes disagree.
struct Differences {
    /// Row-major, outputs × inputs.
    jacobian: Vec<f64>,
    /// Per column: ‖w ∘ (forward − backward)‖ over ‖w ∘ central‖ (0 without a check).
    asymmetry: Vec<f64>,
}

/// A column's index, its central differences and their asymmetry.
type Column = (usize, (Vec<f64>, f64));

/// [`central_differences`], checked against `f(x0)` with the rows weighted by `w` when `check`
/// is `Some((f0, w))`: see [`Differences::asymmetry`].
fn differences<W, E: Send>(
    x0: &[f64],
    steps: &[f64],
    threads: usize,
    worker: impl Fn() -> Result<W, E> + Sync,
    f: impl Fn(&mut W, &[f64]) -> Result<Vec<f64>, E> + Sync,
    check: Option<(&[f64], &[f64])>,
) -> Result<Differences, (usize, E)> {
    let n = x0.len();
    let threads = threads.max(1).min(n.max(1));
    let column = |w: &mut W, i: usize| -> Result<(Vec<f64>, f64), E> {
        let mut x = x0.to_vec();
        let (up, down) = (x0[i] + steps[i], x0[i] - steps[i]);
        x[i] = up;
        let plus = f(w, &x)?;
        x[i] = down;
        let minus = f(w, &x)?;
        let inv = 1.0 / (up - down);
        let central: Vec<f64> = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) * inv)
            .collect();
        let asymmetry = check.map_or(0.0, |(f0, weights)| {
            let (mut gap, mut size) = (0.0, 0.0);
            for (r, w) in weights.iter().enumerate() {
                let forward = (plus[r] - f0[r]) / (up - x0[i]);
                let backward = (f0[r] - minus[r]) / (x0[i] - down);
                gap += (w * (forward - backward)).powi(2);
                size += (w * central[r]).powi(2);
            }
            if size > 0.0 { (gap / size).sqrt() } else { 0.0 }
        });
        Ok((central, asymmetry))
    };
    let columns = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                let (worker, column) = (&worker, &column);
                scope.spawn(move || -> Result<Vec<Column>, (usize, E)> {
                    let mut w = worker().map_err(|e| (t, e))?;
                    (t..n)
                        .step_by(threads)
                        .map(|i| column(&mut w, i).map(|c| (i, c)).map_err(|e| (i, e)))
                        .collect()
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("a differencing thread panicked"))
            .collect::<Result<Vec<_>, _>>()
    })?;
    let m = columns
        .iter()
        .flatten()
        .next()
        .map_or(0, |(_, (c, _))| c.len());
    let mut jacobian = vec![0.0; m * n];
    let mut asymmetry = vec![0.0; n];
    for (i, (col, a)) in columns.into_iter().flatten() {
        asymmetry[i] = a;
        for (r, v) in col.into_iter().enumerate() {
            jacobian[r * n + i] = v;
        }
    }
    Ok(Differences {
        jacobian,
        asymmetry,
    })
}
