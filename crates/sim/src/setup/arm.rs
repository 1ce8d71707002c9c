//! The arm of a scenario: its `ArmModel` and the hydraulic actuator of every joint.
//!
//! A cylinder joint's limits are its end stops: the cylinder's closed length and stroke follow from
//! the pins and the limits (x = l(q) − l_0 ∈ [0, stroke]), so they cannot disagree with the
//! geometry. A rotary joint's vane is centred on the joint's zero: θ = q + range/2 ∈ [0, range].

use crate::error::{ScenarioError, finite};
use crate::scenario::{JointSpec, ScenarioSpec};
use crate::setup::body;
use dualarm_hydraulics::{Actuator, CylinderParams, RotaryParams};
use dualarm_model::arm_model::CYLINDERS;
use dualarm_model::machine::{ArmSetup, Drive, JointActuator};
use dualarm_model::triangle::Triangle;
use dualarm_model::{ArmModel, Cylinder, DOF, JointVector, Link};
use nalgebra::Vector3;
use std::collections::BTreeMap;

fn params_key(joint: usize, table: &str, field: &str) -> String {
    format!("arm.joints[{joint}].{table}.{field}")
}

fn apply<'a>(fields: &'a BTreeMap<String, f64>) -> impl Iterator<Item = (&'a str, f64)> + 'a {
    fields.iter().map(|(k, v)| (k.as_str(), *v))
}

/// A vane actuator and its angle at q = 0 (half its range: the vane is centred on the joint zero).
fn rotary(j: usize, spec: &JointSpec) -> Result<(Actuator, f64), ScenarioError> {
    let geometry = spec.rotary.clone().unwrap_or_default();
    let circuit = spec.hydraulics.clone().unwrap_or_default();
    let params = RotaryParams::default()
        .with(apply(&geometry).chain(apply(&circuit)))
        .map_err(|e| {
            let table = if geometry.contains_key(&e.field) {
                "rotary"
            } else {
                "hydraulics"
            };
            ScenarioError::new(params_key(j, table, &e.field), e.reason)
        })?;
    let half = 0.5 * params.geometry.angular_range;
    let [lo, hi] = spec.limits_deg.map(f64::to_radians);
    if lo < -half || hi > half {
        return Err(ScenarioError::new(
            format!("arm.joints[{j}].limits_deg"),
            format!(
                "must lie inside the vane's range of ±{:.1} degrees",
                half.to_degrees()
            ),
        ));
    }
    Ok((params.actuator(), half))
}

/// Pin-to-pin length at `q`, its closed length and stroke over the limits, checked monotonic.
fn cylinder_stroke(
    j: usize,
    triangle: &Triangle,
    lo: f64,
    hi: f64,
) -> Result<(f64, f64), ScenarioError> {
    let samples = 64;
    let rates: Vec<f64> = (0..=samples)
        .map(|k| {
            triangle
                .at(lo + (hi - lo) * k as f64 / samples as f64)
                .length
                .d1
        })
        .collect();
    let sign = rates[0].signum();
    if rates.iter().any(|r| r.signum() != sign || r.abs() < 1e-3) {
        return Err(ScenarioError::new(
            format!("arm.joints[{j}].cylinder"),
            "the cylinder length must change monotonically, with a lever arm of at least 1 mm, over the joint limits",
        ));
    }
    let (a, b) = (triangle.at(lo).length.value, triangle.at(hi).length.value);
    Ok((a.min(b), (a - b).abs()))
}

/// The left arm (arm 1) of a scenario.
pub fn left_arm(spec: &ScenarioSpec) -> Result<ArmSetup, ScenarioError> {
    let arm = &spec.arm;
    if arm.joints.len() != DOF {
        return Err(ScenarioError::new(
            "arm.joints",
            format!("needs {DOF} joints, got {}", arm.joints.len()),
        ));
    }
    let mut links = Vec::with_capacity(DOF);
    let mut cylinders = Vec::with_capacity(CYLINDERS);
    let mut actuators = Vec::with_capacity(DOF);
    for (j, js) in arm.joints.iter().enumerate() {
        let key = format!("arm.joints[{j}]");
        let [lo, hi] = js.limits_deg.map(f64::to_radians);
        finite(&format!("{key}.limits_deg"), &[lo, hi])?;
        if lo >= hi {
            return Err(ScenarioError::new(
                format!("{key}.limits_deg"),
                "lower must be below upper",
            ));
        }
        links.push(Link {
            placement: body::pose(&format!("{key}.placement"), &js.placement)?,
            body: body::body(&format!("{key}.link"), &js.link)?,
            lower: lo,
            upper: hi,
        });
        let actuator = match (&js.rotary, &js.cylinder) {
            (Some(_), None) => {
                let (model, offset) = rotary(j, js)?;
                JointActuator {
                    drive: Drive::Rotary { offset },
                    model,
                }
            }
            (None, Some(c)) => {
                if js.hydraulics.is_some() {
                    return Err(ScenarioError::new(
                        format!("{key}.hydraulics"),
                        "a cylinder joint takes its hydraulics in cylinder.hydraulics",
                    ));
                }
                let ckey = format!("{key}.cylinder");
                finite(&format!("{ckey}.barrel_pin"), &c.barrel_pin)?;
                finite(&format!("{ckey}.rod_pin"), &c.rod_pin)?;
                let triangle = Triangle {
                    barrel_pin: Vector3::from(c.barrel_pin),
                    rod_pin: Vector3::from(c.rod_pin),
                };
                let (l0, stroke) = cylinder_stroke(j, &triangle, lo, hi)?;
                if c.hydraulics.contains_key("stroke") {
                    return Err(ScenarioError::new(
                        params_key(j, "cylinder.hydraulics", "stroke"),
                        "follows from the pins and the joint limits; do not set it",
                    ));
                }
                let params = CylinderParams::default()
                    .with(apply(&c.hydraulics).chain([("stroke", stroke)]))
                    .map_err(|e| {
                        if e.field == "stroke" {
                            // Derived, not set: name what the user wrote that led to it.
                            ScenarioError::new(
                                ckey.clone(),
                                format!(
                                    "the stroke that its barrel_pin and rod_pin give over \
                                     {key}.limits_deg: {}",
                                    e.reason
                                ),
                            )
                        } else {
                            ScenarioError::new(
                                params_key(j, "cylinder.hydraulics", &e.field),
                                e.reason,
                            )
                        }
                    })?;
                let index = cylinders.len();
                cylinders.push(Cylinder {
                    joint: j,
                    triangle,
                    length_at_zero_stroke: l0,
                    barrel: body::body(&format!("{ckey}.barrel"), &c.barrel)?,
                    rod: body::body(&format!("{ckey}.rod"), &c.rod)?,
                });
                JointActuator {
                    drive: Drive::Cylinder { index },
                    model: params.actuator(),
                }
            }
            _ => {
                return Err(ScenarioError::new(
                    key,
                    "needs exactly one of `rotary` and `cylinder`",
                ));
            }
        };
        actuators.push(actuator);
    }
    let cylinders: [Cylinder; CYLINDERS] = cylinders.try_into().map_err(|c: Vec<Cylinder>| {
        ScenarioError::new(
            "arm.joints",
            format!("needs {CYLINDERS} cylinder joints, got {}", c.len()),
        )
    })?;
    let cylinder_joints = cylinders.map(|c| c.joint);
    let gravity = Vector3::from(spec.world.gravity);
    let model = ArmModel::new(
        body::pose("arm.base", &arm.base)?,
        links.try_into().expect("seven links"),
        body::pose("arm.flange", &arm.flange)?,
        cylinders,
        gravity,
    )
    .map_err(|e| {
        ScenarioError::new(
            format!("arm.joints[{}].cylinder", cylinder_joints[e.cylinder]),
            e.reason,
        )
    })?;
    let posture = JointVector::from_iterator(arm.posture_deg.iter().map(|d| d.to_radians()));
    for (j, link) in model.links.iter().enumerate() {
        if !(link.lower..=link.upper).contains(&posture[j]) {
            return Err(ScenarioError::new(
                format!("arm.posture_deg[{j}]"),
                "must lie inside the joint's limits",
            ));
        }
    }
    Ok(ArmSetup {
        model,
        actuators: actuators.try_into().expect("seven actuators"),
        posture,
    })
}
