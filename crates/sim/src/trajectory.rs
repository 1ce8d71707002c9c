//! The desired path of {O}: the seed's eq. (29).
//!
//! x = c_x; y = r sin(2π(t − t_h)/T) + c_y; z = −r cos(2π(t − t_h)/T) + c_z for t ≥ t_h, and the
//! lowest point (c_x, c_y, c_z − r) before: the path starts with a velocity step of 2πr/T at t_h,
//! as in the paper. The orientation is constant (the start pose, aligned with the world).

use crate::scenario::TrajectorySpec;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Desired position, velocity and acceleration of {O} at one time (world axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// x_d (m).
    pub position: Vector3<f64>,
    /// ẋ_d (m/s).
    pub velocity: Vector3<f64>,
    /// ẍ_d (m/s²).
    pub acceleration: Vector3<f64>,
}

/// The path at time `t` (s).
pub fn path_point(spec: &TrajectorySpec, t: f64) -> PathPoint {
    let c = Vector3::from(spec.centre);
    let r = spec.radius;
    if t < spec.hold {
        return PathPoint {
            position: c - Vector3::new(0.0, 0.0, r),
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        };
    }
    let w = 2.0 * PI / spec.period;
    // The phase φ and its rates: φ̇ ramps linearly from 0 to ω over `ramp_in_s`, then stays.
    let tau = t - spec.hold;
    let ramp = spec.ramp_in_s;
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
    }
}
