//! The held object and its grasp frames {T1}, {T2}.

use crate::error::{ScenarioError, finite};
use crate::scenario::ObjectSpec;
use crate::setup::body;
use dualarm_model::internal_force::{Weight, optimal_internal_map};
use dualarm_model::machine::ObjectModel;

/// Builds and checks the object.
pub fn object_model(o: &ObjectSpec) -> Result<ObjectModel, ScenarioError> {
    let body = body::body(
        "object",
        &crate::scenario::BodySpec {
            mass: o.mass,
            com: o.com,
            inertia: o.inertia,
        },
    )?;
    finite("object.size", &o.size)?;
    if o.size.iter().any(|s| *s <= 0.0) {
        return Err(ScenarioError::new("object.size", "every edge must be > 0"));
    }
    let left = body::pose("object.grasp_left", &o.grasp_left)?;
    let model = ObjectModel {
        body,
        grasp_left: left,
        grasp_right: left.mirrored(),
    };
    // The rest state and the metrics solve eq. (26) for these grasps; far-off grasps make its
    // normal matrix singular in floating point.
    if optimal_internal_map(
        &model.grasp_left.u(),
        &model.grasp_right.u(),
        &Weight::identity(),
    )
    .is_none()
    {
        return Err(ScenarioError::new(
            "object.grasp_left",
            "the two grasps make eq. (26)'s least-squares problem singular",
        ));
    }
    Ok(model)
}
