//! The closed loop linearised about a point of a run: the discrete-time state matrix A of one
//! control period, by central differences on the snapshot vector ([`crate::snapshot`]).
//!
//! The run is advanced to the tick nearest `at`, its snapshot s0 taken, and each continuous
//! state i perturbed by ±h_i in a copy (`s0.with_vector`); a run restored from the copy runs one
//! tick, and column i of A is the difference of the two vectors read after it over 2 h_i. The
//! vector holds every continuous state of the loop, the controller's filters' delays among them;
//! what is outside it ([`crate::snapshot::Snapshot::discrete`]: counters, generators, flags) is
//! restored from s0 unperturbed. The valve commands' B is not computed (it needs a hook into the
//! tick).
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

use crate::closed_loop::{self, ClosedLoop};
use crate::error::ScenarioError;
use crate::setup::Setup;
use crate::snapshot::Snapshot;
use std::time::Instant;

/// How [`linearize`] differentiates.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearizeOptions {
    /// Each state's step as a fraction of its typical size (the module's table).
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

/// The discrete-time linear model of one control period about a snapshot: x(k+1) − x0' ≈
/// A (x(k) − x0) on the snapshot vector, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// The states, as [`Snapshot::names`].
    pub names: Vec<String>,
    /// A, n × n, row-major: `a[r * n + c]` is ∂x_r(k+1)/∂x_c(k).
    pub a: Vec<f64>,
    /// The number of states.
    pub n: usize,
    /// The control period A spans (s).
    pub period: f64,
    /// The time of the snapshot linearised about (s): the tick nearest the requested time.
    pub at: f64,
    /// The controller's registry name.
    pub controller: String,
    /// The state linearised about, x0.
    pub x0: Vec<f64>,
    /// Each state's step h_i.
    pub steps: Vec<f64>,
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

/// The loop of `setup` under `kind` (the scenario's controller when `None`), linearised about
/// its snapshot at the tick nearest `at` (s): see the module's documentation. An error names
/// `at` when that tick is not followed by one more within the duration or the run stops before
/// it, and the state whose perturbed tick failed.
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
    let x0 = s0.vector();
    let names = s0.names();
    let n = x0.len();
    let steps: Vec<f64> = names
        .iter()
        .zip(&x0)
        .map(|(name, &x)| options.relative_step * typical_size(name, x))
        .collect();
    let a = central_differences(
        &x0,
        &steps,
        options.threads,
        || closed_loop::run(setup, kind).map_err(|e| e.to_string()),
        |run, x| after_one_tick(&mut **run, &s0, x),
    )
    .map_err(|(i, why)| ScenarioError::new("at", format!("{}: {why}", names[i])))?;
    Ok(LinearModel {
        names,
        a,
        n,
        period,
        at: s0.time(),
        controller: run.controller_name().to_string(),
        x0,
        steps,
        wall_s: begin.elapsed().as_secs_f64(),
    })
}

/// The snapshot vector one tick after `s0` with its vector set to `x`.
fn after_one_tick(run: &mut dyn ClosedLoop, s0: &Snapshot, x: &[f64]) -> Result<Vec<f64>, String> {
    let start = s0.with_vector(x).map_err(|e| e.to_string())?;
    run.restore(&start).map_err(|e| e.to_string())?;
    if run.advance(1) != 1 {
        let why = run
            .error()
            .map_or_else(|| "the run ended".to_string(), |e| e.to_string());
        return Err(format!("the perturbed tick failed: {why}"));
    }
    Ok(run.snapshot().vector())
}

/// The Jacobian of `f` at `x0` by central differences with the steps `steps`, row-major (m × n
/// for an `f` of m outputs): column i is (f(x0 + h_i e_i) − f(x0 − h_i e_i)) over the step
/// actually taken (rounding makes it differ from 2 h_i in the last bits). Columns go to
/// `threads` threads, each evaluating `f` with a worker of its own that `worker` makes (a run to
/// restore and advance). An error names the column whose evaluation failed (or, for a worker
/// that could not be made, its thread's first column).
pub fn central_differences<W, E>(
    x0: &[f64],
    steps: &[f64],
    threads: usize,
    worker: impl Fn() -> Result<W, E> + Sync,
    f: impl Fn(&mut W, &[f64]) -> Result<Vec<f64>, E> + Sync,
) -> Result<Vec<f64>, (usize, E)>
where
    E: Send,
{
    let n = x0.len();
    let threads = threads.max(1).min(n.max(1));
    let column = |w: &mut W, i: usize| -> Result<Vec<f64>, E> {
        let mut x = x0.to_vec();
        let (up, down) = (x0[i] + steps[i], x0[i] - steps[i]);
        x[i] = up;
        let plus = f(w, &x)?;
        x[i] = down;
        let minus = f(w, &x)?;
        let inv = 1.0 / (up - down);
        Ok(plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) * inv)
            .collect())
    };
    let columns = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                let (worker, column) = (&worker, &column);
                scope.spawn(move || -> Result<Vec<(usize, Vec<f64>)>, (usize, E)> {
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
    let m = columns.iter().flatten().next().map_or(0, |(_, c)| c.len());
    let mut jacobian = vec![0.0; m * n];
    for (i, col) in columns.into_iter().flatten() {
        for (r, v) in col.into_iter().enumerate() {
            jacobian[r * n + i] = v;
        }
    }
    Ok(jacobian)
}
