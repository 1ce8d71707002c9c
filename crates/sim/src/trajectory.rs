//! The desired path of {O}: the paper's eq. (29), or rest-to-rest moves through waypoints.
//!
//! Eq. (29): x = c_x; y = r sin(2π(t − t_h)/T) + c_y; z = −r cos(2π(t − t_h)/T) + c_z for t ≥ t_h,
//! and the lowest point (c_x, c_y, c_z − r) before: the path starts with a velocity step of 2πr/T
//! at t_h, as in the paper; the orientation is the world's throughout (ω_d = 0). Waypoints:
//! minimum-jerk segments that start and end at rest, so that ẋ_d and ẍ_d are continuous and
//! analytic (the object controller's feedforward needs ẍ_d). A waypoint may carry an orientation
//! (roll, pitch, yaw in degrees, the `rpy_deg` convention): each segment turns about the fixed
//! axis of the relative rotation R_0ᵀ R_1 with the same minimum-jerk profile,
//! R(t) = R_0 exp(s(τ) φ), φ the rotation vector of R_0ᵀ R_1, so that ω_d = ṡ R_0 φ and
//! ω̇_d = s̈ R_0 φ (world axes) are continuous and zero at every waypoint.

use crate::error::ScenarioError;
use crate::scenario::{TrajectoryKind, TrajectorySpec};
use dualarm_model::Pose;
use dualarm_model::spatial::rotation_vector;
use dualarm_vdc_core::object_controller::ObjectDesired;
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

/// Desired motion of {O} at one time (world axes): what the object controller is asked for.
pub type PathPoint = ObjectDesired;

/// A pose {O} passes through at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// When (s).
    pub time: f64,
    /// Where (m).
    pub position: Vector3<f64>,
    /// ^W R_D there (the world's when the waypoint gives no orientation).
    pub rotation: Rotation3<f64>,
}

/// Eq. (29)'s circle in the yOz plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre (m).
    pub centre: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Period T (s).
    pub period: f64,
    /// Hold at the lowest point before the circle starts (s).
    pub hold: f64,
    /// Ramp of the phase rate from 0 to 2π/T after the hold (s); 0 is the paper's step.
    pub ramp_in_s: f64,
}

/// A checked path.
#[derive(Clone, Debug, PartialEq)]
pub enum Path {
    /// Eq. (29).
    Circle(Circle),
    /// Waypoints with strictly increasing times; at rest at each.
    Waypoints(Vec<Waypoint>),
}

fn missing(key: &str) -> ScenarioError {
    ScenarioError::new(key, "missing: kind = \"circle\" needs it")
}

fn positive(key: &str, v: Option<f64>) -> Result<f64, ScenarioError> {
    let v = v.ok_or_else(|| missing(key))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::new(
            key,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

impl Path {
    /// Checks the scenario's `[trajectory]` and builds its path. A circle needs `centre`,
    /// `radius`, `period` and `hold` (and `ramp_in_s`, default 0); waypoints need `waypoints`
    /// and ignore those (a file that extends `paper` inherits them).
    pub fn from_spec(spec: &TrajectorySpec) -> Result<Self, ScenarioError> {
        match spec.kind {
            TrajectoryKind::Circle => {
                if !(spec.ramp_in_s.is_finite() && spec.ramp_in_s >= 0.0) {
                    return Err(ScenarioError::new(
                        "trajectory.ramp_in_s",
                        "must be finite and >= 0",
                    ));
                }
                if !spec.waypoints.is_empty() {
                    return Err(ScenarioError::new(
                        "trajectory.waypoints",
                        "only used by kind = \"waypoints\"",
                    ));
                }
                let centre = spec.centre.ok_or_else(|| missing("trajectory.centre"))?;
                if !centre.iter().all(|c| c.is_finite()) {
                    return Err(ScenarioError::new("trajectory.centre", "must be finite"));
                }
                let hold = spec.hold.ok_or_else(|| missing("trajectory.hold"))?;
                if !(hold.is_finite() && hold >= 0.0) {
                    return Err(ScenarioError::new(
                        "trajectory.hold",
                        "must be finite and >= 0",
                    ));
                }
                Ok(Path::Circle(Circle {
                    centre: Vector3::from(centre),
                    radius: positive("trajectory.radius", spec.radius)?,
                    period: positive("trajectory.period", spec.period)?,
                    hold,
                    ramp_in_s: spec.ramp_in_s,
                }))
            }
            TrajectoryKind::Waypoints => {
                let w = &spec.waypoints;
                if w.len() < 2 {
                    return Err(ScenarioError::new(
                        "trajectory.waypoints",
                        "needs at least two [t, x, y, z] (or [t, x, y, z, roll, pitch, yaw]) points",
                    ));
                }
                let width = w[0].len();
                let mut points: Vec<Waypoint> = Vec::with_capacity(w.len());
                for (i, p) in w.iter().enumerate() {
                    let key = format!("trajectory.waypoints[{i}]");
                    if !(p.len() == 4 || p.len() == 7) || p.len() != width {
                        return Err(ScenarioError::new(
                            key,
                            format!(
                                "every point is [t, x, y, z] or every point is [t, x, y, z, \
                                 roll, pitch, yaw] (degrees); the first has {width} entries, \
                                 this one {}",
                                p.len()
                            ),
                        ));
                    }
                    if !p.iter().all(|v| v.is_finite()) {
                        return Err(ScenarioError::new(key, "must be finite"));
                    }
                    let earlier = points.last().map_or(f64::NEG_INFINITY, |w| w.time);
                    if p[0] <= earlier || p[0] < 0.0 {
                        return Err(ScenarioError::new(
                            key,
                            "times must be >= 0 and strictly increasing",
                        ));
                    }
                    let rotation = match p.len() {
                        7 => {
                            let [r, pi, y] = [p[4], p[5], p[6]].map(f64::to_radians);
                            Rotation3::from_euler_angles(r, pi, y)
                        }
                        _ => Rotation3::identity(),
                    };
                    points.push(Waypoint {
                        time: p[0],
                        position: Vector3::new(p[1], p[2], p[3]),
                        rotation,
                    });
                }
                Ok(Path::Waypoints(points))
            }
        }
    }

    /// When the motion starts (s): the circle's hold, or the first waypoint's time. The step
    /// window of the metrics is the half second after it.
    pub fn motion_start(&self) -> f64 {
        match self {
            Path::Circle(c) => c.hold,
            Path::Waypoints(w) => w[0].time,
        }
    }

    /// {O}'s pose at the start (eq. 29: the circle's lowest point, aligned with the world).
    pub fn start_pose(&self) -> Pose {
        let p = self.at(0.0);
        Pose::new(p.rotation, p.position)
    }

    /// The key that places the path's start: an error about reaching it names this.
    pub fn start_key(&self) -> &'static str {
        match self {
            Path::Circle(_) => "trajectory.centre",
            Path::Waypoints(_) => "trajectory.waypoints[0]",
        }
    }

    /// The key that places the whole path.
    pub fn key(&self) -> &'static str {
        match self {
            Path::Circle(_) => "trajectory.centre",
            Path::Waypoints(_) => "trajectory.waypoints",
        }
    }

    /// The phase ramp after the hold (s): the circle's `ramp_in_s`; waypoints start at rest.
    pub fn ramp_in_s(&self) -> f64 {
        match self {
            Path::Circle(c) => c.ramp_in_s,
            Path::Waypoints(_) => 0.0,
        }
    }

    /// The path at time `t` (s).
    pub fn at(&self, t: f64) -> PathPoint {
        match self {
            Path::Circle(c) => c.at(t),
            Path::Waypoints(w) => waypoints_at(w, t),
        }
    }
}

impl Circle {
    fn at(&self, t: f64) -> PathPoint {
        let (c, r) = (self.centre, self.radius);
        if t < self.hold {
            return PathPoint::at_rest(c - Vector3::new(0.0, 0.0, r), Rotation3::identity());
        }
        let w = 2.0 * PI / self.period;
        // The phase φ and its rates: φ̇ ramps linearly from 0 to ω over `ramp_in_s`, then stays.
        let tau = t - self.hold;
        let ramp = self.ramp_in_s;
        let (phi, phi_d, phi_dd) = if tau < ramp {
            (0.5 * w * tau * tau / ramp, w * tau / ramp, w / ramp)
        } else {
            (w * (tau - 0.5 * ramp), w, 0.0)
        };
        let (s, co) = phi.sin_cos();
        PathPoint {
            position: c + Vector3::new(0.0, r * s, -r * co),
            velocity: Vector3::new(0.0, r * co, r * s) * phi_d,
            acceleration: Vector3::new(0.0, r * co, r * s) * phi_dd
                + Vector3::new(0.0, -r * s, r * co) * (phi_d * phi_d),
            ..PathPoint::at_rest(Vector3::zeros(), Rotation3::identity())
        }
    }
}

/// Rest-to-rest minimum-jerk segments, s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (Flash and Hogan), in position
/// and in the rotation vector of each segment's relative rotation: at rest at the first point
/// before its time and at the last after its time.
fn waypoints_at(w: &[Waypoint], t: f64) -> PathPoint {
    let (first, last) = (w[0], w[w.len() - 1]);
    if t <= first.time {
        return PathPoint::at_rest(first.position, first.rotation);
    }
    if t >= last.time {
        return PathPoint::at_rest(last.position, last.rotation);
    }
    // The segment [t_i, t_{i+1}) holding t: the first point later than t ends it.
    let end = w.partition_point(|p| p.time <= t);
    let (a, b) = (w[end - 1], w[end]);
    let span = b.time - a.time;
    let tau = (t - a.time) / span;
    let (t2, t3) = (tau * tau, tau * tau * tau);
    let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
    let s_d = 30.0 * t2 * (1.0 - tau) * (1.0 - tau) / span;
    let s_dd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (span * span);
    let d = b.position - a.position;
    // φ in R_0's axes; the axis is fixed during the segment, so in the world it is R_0 φ.
    let phi = rotation_vector(&(a.rotation.inverse() * b.rotation));
    let axis = a.rotation * phi;
    PathPoint {
        position: a.position + d * s,
        velocity: d * s_d,
        acceleration: d * s_dd,
        rotation: a.rotation * Rotation3::from_scaled_axis(phi * s),
        angular_velocity: axis * s_d,
        angular_acceleration: axis * s_dd,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> TrajectorySpec {
        toml::from_str(text).unwrap()
    }

    fn waypoints() -> Path {
        Path::from_spec(&spec(
            "kind = \"waypoints\"\nduration = 9.0\n\
             waypoints = [[1.0, 0.0, 1.5, 1.05], [3.5, 0.0, 1.5, 1.35], [6.0, 0.1, 1.3, 1.35]]",
        ))
        .unwrap()
    }

    #[test]
    fn waypoints_are_reached_at_rest_and_held_outside_their_times() {
        let path = waypoints();
        assert_eq!(path.motion_start(), 1.0);
        for (t, x) in [(0.0, [0.0, 1.5, 1.05]), (1.0, [0.0, 1.5, 1.05])]
            .into_iter()
            .chain([
                (3.5, [0.0, 1.5, 1.35]),
                (6.0, [0.1, 1.3, 1.35]),
                (9.0, [0.1, 1.3, 1.35]),
            ])
        {
            let p = path.at(t);
            assert!((p.position - Vector3::from(x)).norm() < 1e-15, "t = {t}");
            assert!(
                p.velocity.norm() < 1e-15 && p.acceleration.norm() < 1e-12,
                "t = {t}"
            );
        }
        // Halfway through a minimum-jerk segment: half the distance at 15/8 of the mean speed.
        let mid = path.at(2.25);
        assert!((mid.position.z - 1.2).abs() < 1e-15);
        assert!((mid.velocity.z - 1.875 * 0.3 / 2.5).abs() < 1e-15);
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_the_path() {
        let path = waypoints();
        let h = 1e-5;
        let mut t: f64 = 0.7;
        while t < 6.5 {
            let (a, p, b) = (path.at(t - h), path.at(t), path.at(t + h));
            let v = (b.position - a.position) / (2.0 * h);
            let acc = (b.velocity - a.velocity) / (2.0 * h);
            assert!(
                (v - p.velocity).norm() < 1e-8,
                "t = {t}: {v} vs {}",
                p.velocity
            );
            assert!((acc - p.acceleration).norm() < 1e-6, "t = {t}");
            t += 0.0937;
        }
    }

    fn turning() -> Path {
        Path::from_spec(&spec(
            "kind = \"waypoints\"\nduration = 9.0\nwaypoints = [\
             [1.0, 0.0, 1.5, 1.05, 0, 0, 0], [3.5, 0.0, 1.6, 1.05, 15, 0, 0], \
             [6.0, 0.1, 1.5, 1.1, -15, 10, 30]]",
        ))
        .unwrap()
    }

    #[test]
    fn orientations_are_reached_at_rest_and_turn_with_continuous_rates() {
        let path = turning();
        let rpy = |r: f64, p: f64, y: f64| {
            Rotation3::from_euler_angles(r.to_radians(), p.to_radians(), y.to_radians())
        };
        for (t, r) in [
            (0.0, rpy(0.0, 0.0, 0.0)),
            (3.5, rpy(15.0, 0.0, 0.0)),
            (9.0, rpy(-15.0, 10.0, 30.0)),
        ] {
            let p = path.at(t);
            assert!(p.rotation.angle_to(&r) < 1e-12, "t = {t}");
            assert!(p.angular_velocity.norm() < 1e-15, "t = {t}");
        }
        // Halfway through the first turn: half of 15° about x.
        let mid = path.at(2.25);
        assert!(mid.rotation.angle_to(&rpy(7.5, 0.0, 0.0)) < 1e-12);
        // ω_d and ω̇_d are the derivatives of R_d (world axes), by central differences.
        let h = 1e-5;
        let mut t: f64 = 0.9;
        while t < 6.2 {
            let (a, p, b) = (path.at(t - h), path.at(t), path.at(t + h));
            let w = rotation_vector(&(b.rotation * a.rotation.inverse())) / (2.0 * h);
            let dw = (b.angular_velocity - a.angular_velocity) / (2.0 * h);
            assert!(
                (w - p.angular_velocity).norm() < 1e-8,
                "t = {t}: {w} vs {}",
                p.angular_velocity
            );
            assert!((dw - p.angular_acceleration).norm() < 1e-6, "t = {t}");
            t += 0.0937;
        }
        // A position-only path keeps the world's orientation.
        assert_eq!(waypoints().at(2.0).rotation, Rotation3::identity());
    }

    #[test]
    fn bad_paths_are_refused_naming_the_key() {
        for (text, key) in [
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[0.0, 0.0, 0.0, 0.0]]",
                "trajectory.waypoints",
            ),
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[1.0, 0, 0, 0], [1.0, 1, 0, 0]]",
                "trajectory.waypoints[1]",
            ),
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[-1.0, 0, 0, 0], [1.0, 1, 0, 0]]",
                "trajectory.waypoints[0]",
            ),
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[0.0, 0, 0, 0], [1.0, nan, 0, 0]]",
                "trajectory.waypoints[1]",
            ),
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[0.0, 0, 0, 0], [1.0, 1, 0, 0, 5, 0, 0]]",
                "trajectory.waypoints[1]",
            ),
            (
                "kind = \"waypoints\"\nduration = 1.0\nwaypoints = [[0.0, 0, 0, 0, 0], [1.0, 1, 0, 0, 5]]",
                "trajectory.waypoints[0]",
            ),
            (
                "duration = 1.0\nradius = 0.2\nperiod = 5.0\nhold = 1.0",
                "trajectory.centre",
            ),
            (
                "duration = 1.0\ncentre = [0, 0, 0]\nperiod = 5.0\nhold = 1.0",
                "trajectory.radius",
            ),
            (
                "duration = 1.0\ncentre = [0, 0, 0]\nradius = 0.2\nperiod = 5.0\nhold = 1.0\n\
                 waypoints = [[0.0, 0, 0, 0], [1.0, 1, 0, 0]]",
                "trajectory.waypoints",
            ),
        ] {
            let e = Path::from_spec(&spec(text)).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
        }
    }
}
