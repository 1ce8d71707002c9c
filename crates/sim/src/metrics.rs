//! The metrics every run reports (issue 4's definitions, shared by every later run).
//!
//! - position error: the components of x_d − x in world axes, from the plant's true pose;
//! - orientation error: the rotation vector of R_d Rᵀ in world axes, in degrees;
//! - each `_max_` value: the maximum over the run of the largest absolute x, y, z component;
//! - each `_rms_` value: the RMS over the run of the Euclidean norm;
//! - valve saturation: the share of (valve, tick) pairs with |command| ≥ 1 before the clip.

use crate::log::Log;

/// The shared metrics of a run that tracks a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingMetrics {
    /// Largest absolute component of the position error over the run (m).
    pub position_error_max_m: f64,
    /// RMS of the position error's norm (m).
    pub position_error_rms_m: f64,
    /// Largest absolute component of the orientation error (degrees).
    pub orientation_error_max_deg: f64,
    /// RMS of the orientation error's norm (degrees).
    pub orientation_error_rms_deg: f64,
    /// Share of (valve, tick) pairs saturated before the clip.
    pub valve_saturation_fraction: f64,
    /// Largest absolute position error component inside the step window (m).
    pub position_error_step_window_max_m: f64,
    /// Largest absolute position error component outside it (m).
    pub position_error_max_excl_step_m: f64,
}

fn max_abs(row: &[f64]) -> f64 {
    row.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

fn norm_squared(row: &[f64]) -> f64 {
    row.iter().map(|v| v * v).sum()
}

/// The metrics of a log with channels `time`, `position_error` (3), `orientation_error_deg` (3)
/// and `valve_commands_unsaturated`, the step window being [`window.0`, `window.1`) s.
pub fn tracking_metrics(log: &Log, window: (f64, f64)) -> Option<TrackingMetrics> {
    let n = log.rows();
    let time = &log.channel("time")?.data;
    let pos = log.channel("position_error")?;
    let rot = log.channel("orientation_error_deg")?;
    let valves = log.channel("valve_commands_unsaturated")?;
    if n == 0 {
        return None;
    }
    let mut m = TrackingMetrics {
        position_error_max_m: 0.0,
        position_error_rms_m: 0.0,
        orientation_error_max_deg: 0.0,
        orientation_error_rms_deg: 0.0,
        valve_saturation_fraction: 0.0,
        position_error_step_window_max_m: 0.0,
        position_error_max_excl_step_m: 0.0,
    };
    let (mut p2, mut r2) = (0.0, 0.0);
    for ((t, p), r) in time
        .iter()
        .zip(pos.data.chunks_exact(3))
        .zip(rot.data.chunks_exact(3))
    {
        let e = max_abs(p);
        m.position_error_max_m = m.position_error_max_m.max(e);
        if *t >= window.0 && *t < window.1 {
            m.position_error_step_window_max_m = m.position_error_step_window_max_m.max(e);
        } else {
            m.position_error_max_excl_step_m = m.position_error_max_excl_step_m.max(e);
        }
        m.orientation_error_max_deg = m.orientation_error_max_deg.max(max_abs(r));
        p2 += norm_squared(p);
        r2 += norm_squared(r);
    }
    m.position_error_rms_m = (p2 / n as f64).sqrt();
    m.orientation_error_rms_deg = (r2 / n as f64).sqrt();
    let saturated = valves.data.iter().filter(|u| u.abs() >= 1.0).count();
    m.valve_saturation_fraction = saturated as f64 / valves.data.len() as f64;
    Some(m)
}
