//! From scenario entries to model types, with physical checks that name the key.

use crate::error::{ScenarioError, finite};
use crate::scenario::{BodySpec, PoseSpec};
use dualarm_model::{Pose, RigidBody};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// A pose from its scenario entry.
pub fn pose(key: &str, p: &PoseSpec) -> Result<Pose, ScenarioError> {
    finite(&format!("{key}.xyz"), &p.xyz)?;
    finite(&format!("{key}.rpy_deg"), &p.rpy_deg)?;
    let [r, pi, y] = p.rpy_deg.map(f64::to_radians);
    Ok(Pose::new(
        Rotation3::from_euler_angles(r, pi, y),
        Vector3::from(p.xyz),
    ))
}

/// A rigid body from its scenario entry: positive mass, a physically possible inertia tensor
/// (positive principal moments that satisfy the triangle inequality).
pub fn body(key: &str, b: &BodySpec) -> Result<RigidBody, ScenarioError> {
    if !(b.mass.is_finite() && b.mass > 0.0) {
        return Err(ScenarioError::new(
            format!("{key}.mass"),
            format!("must be finite and > 0, got {}", b.mass),
        ));
    }
    finite(&format!("{key}.com"), &b.com)?;
    let ikey = format!("{key}.inertia");
    finite(&ikey, &b.inertia)?;
    let [xx, yy, zz, xy, xz, yz] = b.inertia;
    let inertia = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let p = inertia.symmetric_eigenvalues();
    let tol = 1e-12 * p.amax();
    let triangle =
        p[0] + p[1] >= p[2] - tol && p[1] + p[2] >= p[0] - tol && p[0] + p[2] >= p[1] - tol;
    if p.min() <= 0.0 || !triangle {
        return Err(ScenarioError::new(
            ikey,
            format!(
                "principal moments {:?} are not those of a physical body",
                p.as_slice()
            ),
        ));
    }
    Ok(RigidBody {
        mass: b.mass,
        com: Vector3::from(b.com),
        inertia,
    })
}
