//! The held object and its grasp frames {T1}, {T2}.

use crate::convert;
use crate::error::{ScenarioError, finite};
use crate::scenario::ObjectSpec;
use dualarm_vdc_core::{Pose, RigidBody};

/// The object as a rigid body described in {O} (its centroid), and the grasp frames in {O}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectModel {
    /// Inertial parameters in {O}.
    pub body: RigidBody,
    /// Pose of {T1} (left grasp) in {O}.
    pub grasp_left: Pose,
    /// Pose of {T2} (right grasp) in {O}: the mirror image of {T1} in the plane x = 0.
    pub grasp_right: Pose,
}

/// Builds and checks the object.
pub fn object_model(o: &ObjectSpec) -> Result<ObjectModel, ScenarioError> {
    let body = convert::body(
        "object",
        &crate::scenario::BodySpec {
            mass: o.mass,
            com: [0.0; 3],
            inertia: o.inertia,
        },
    )?;
    finite("object.size", &o.size)?;
    if o.size.iter().any(|s| *s <= 0.0) {
        return Err(ScenarioError::new("object.size", "every edge must be > 0"));
    }
    let left = convert::pose("object.grasp_left", &o.grasp_left)?;
    Ok(ObjectModel {
        body,
        grasp_left: left,
        grasp_right: left.mirrored(),
    })
}
