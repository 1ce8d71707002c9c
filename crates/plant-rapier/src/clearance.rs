//! Clearance between the arms, the object and the supports, by parry's geometric queries (the
//! collision layer under rapier): each link a capsule along its segment, from its joint to the
//! next joint (the last link to the flange), the object and the supports their boxes.

use crate::convert::{from_vec, to_pose, to_vec};
use crate::surroundings::Surroundings;
use dualarm_model::{ArmModel, DOF, JointVector, Pose};
use nalgebra::Vector3;
use rapier3d_f64::math::Pose as RPose;
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Capsule, Cuboid, Shape};

/// Signed distance between two placed shapes (m): negative by the depth they overlap.
pub(crate) fn signed_distance(p1: &RPose, s1: &dyn Shape, p2: &RPose, s2: &dyn Shape) -> f64 {
    query::contact(p1, s1, p2, s2, f64::MAX)
        .ok()
        .flatten()
        .map_or(f64::INFINITY, |c| c.dist)
}

/// A link's radius by default: a tenth of its segment's length, at least 4 cm.
pub fn default_link_radius(length: f64) -> f64 {
    (0.1 * length).max(0.04)
}

/// Each link's segment in its own frame: from the joint's origin to the next joint's (the last
/// link's to the flange's).
pub fn link_segments(arm: &ArmModel) -> [f64; DOF] {
    std::array::from_fn(|j| arm.segment_end(j).norm())
}

/// The closest pair of one kind at one posture: its signed distance (m) and which parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    /// Signed distance (m): negative while the shapes overlap.
    pub distance: f64,
    /// The first part (a link index 0..7 of arm 1, or of the arm named by the kind).
    pub first: usize,
    /// The second part (a link of arm 2, or a support's index; 0 for the object).
    pub second: usize,
}

impl Closest {
    const NONE: Closest = Closest {
        distance: f64::INFINITY,
        first: 0,
        second: 0,
    };

    fn keep(&mut self, distance: f64, first: usize, second: usize) {
        if distance < self.distance {
            *self = Closest {
                distance,
                first,
                second,
            };
        }
    }

    /// [`Closest::keep`] for a pair known to be at least `bound` apart: the exact
    /// `distance` is computed only when it could be closer than the closest so far, so the result
    /// is the one every pair's query would give.
    fn keep_bounded(
        &mut self,
        bound: f64,
        distance: impl FnOnce() -> f64,
        first: usize,
        second: usize,
    ) {
        // The margin covers the bound's own rounding (1e-15 m at these sizes).
        if bound - 1e-9 < self.distance {
            self.keep(distance(), first, second);
        }
    }
}

/// A sphere holding a shape: two shapes are at least |c₁ − c₂| − r₁ − r₂ apart.
#[derive(Clone, Copy, Debug)]
struct Sphere {
    center: Vector3<f64>,
    radius: f64,
}

impl Sphere {
    /// Around the capsule of radius `r` along a–b.
    fn capsule(a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> Self {
        Self {
            center: (a + b) * 0.5,
            radius: 0.5 * (b - a).norm() + r,
        }
    }

    /// Around the box `cuboid` centred at `center`.
    fn cuboid(center: Vector3<f64>, cuboid: &Cuboid) -> Self {
        Self {
            center,
            radius: from_vec(cuboid.half_extents).norm(),
        }
    }

    /// A lower bound of the distance between the shapes `self` and `other` hold.
    fn apart(&self, other: &Sphere) -> f64 {
        (self.center - other.center).norm() - self.radius - other.radius
    }
}

/// The clearances at one posture of both arms and the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearances {
    /// Between a link of arm 1 and one of arm 2 (the two last links, welded to the object's ends
    /// and so a constant distance apart, left out).
    pub arms: Closest,
    /// Between each arm's links (the last, which holds the object, left out) and the object.
    pub object: [Closest; 2],
    /// Between each arm's links and the supports (infinite without supports).
    pub supports: [Closest; 2],
}

/// The shapes of both arms, the object and the supports.
#[derive(Clone, Debug)]
pub struct Clearance {
    arms: [ArmModel; 2],
    radii: [[f64; DOF]; 2],
    object: Cuboid,
    supports: Vec<(RPose, Cuboid)>,
}

impl Clearance {
    /// The shapes of `arms` with each link's radius (m) and of `surroundings`.
    pub fn new(arms: [ArmModel; 2], radii: [[f64; DOF]; 2], surroundings: &Surroundings) -> Self {
        Self {
            arms,
            radii,
            object: Cuboid::new(to_vec(&(surroundings.object_size * 0.5))),
            supports: surroundings
                .supports
                .iter()
                .map(|s| {
                    (
                        RPose::from_translation(to_vec(&s.center)),
                        Cuboid::new(to_vec(&(s.size * 0.5))),
                    )
                })
                .collect(),
        }
    }

    /// Each arm's links as capsules in the world at `q`, with their bounding spheres.
    fn capsules(&self, q: &[JointVector; 2]) -> [[(Capsule, Sphere); DOF]; 2] {
        std::array::from_fn(|i| {
            let arm = &self.arms[i];
            let poses = arm.link_poses(&q[i]);
            std::array::from_fn(|j| {
                let a = poses[j].translation;
                let b = poses[j].transform_point(&arm.segment_end(j));
                let r = self.radii[i][j];
                (
                    Capsule::new(to_vec(&a), to_vec(&b), r),
                    Sphere::capsule(&a, &b, r),
                )
            })
        })
    }

    /// The clearances with the arms at `q` and {O} at `object`. Parry's query runs only for the
    /// pairs whose bounding spheres could be closer than the closest pair found so far.
    pub fn at(&self, q: &[JointVector; 2], object: &Pose) -> Clearances {
        let capsules = self.capsules(q);
        let here = RPose::IDENTITY;
        let mut out = Clearances {
            arms: Closest::NONE,
            object: [Closest::NONE; 2],
            supports: [Closest::NONE; 2],
        };
        for (j, (a, sa)) in capsules[0].iter().enumerate() {
            for (k, (b, sb)) in capsules[1].iter().enumerate() {
                if j + 1 < DOF || k + 1 < DOF {
                    let d = || signed_distance(&here, a, &here, b);
                    out.arms.keep_bounded(sa.apart(sb), d, j, k);
                }
            }
        }
        let box_pose = to_pose(object);
        let box_sphere = Sphere::cuboid(object.translation, &self.object);
        for (i, arm) in capsules.iter().enumerate() {
            for (j, (c, sc)) in arm.iter().enumerate() {
                if j + 1 < DOF {
                    let d = || signed_distance(&here, c, &box_pose, &self.object);
                    out.object[i].keep_bounded(sc.apart(&box_sphere), d, j, 0);
                }
                for (s, (pose, shape)) in self.supports.iter().enumerate() {
                    let sphere = Sphere::cuboid(from_vec(pose.translation), shape);
                    let d = || signed_distance(&here, c, pose, shape);
                    out.supports[i].keep_bounded(sc.apart(&sphere), d, j, s);
                }
            }
        }
        out
    }
}
