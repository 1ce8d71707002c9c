//! Clearance between the arms, the object and the supports, by parry's geometric queries (the
//! collision layer under rapier): each link a capsule along its segment, from its joint to the
//! next joint (the last link to the flange), the object and the supports their boxes.

use crate::convert::{from_vec, to_pose, to_vec};
use crate::surroundings::Surroundings;
use dualarm_model::{ArmModel, DOF, JointVector, Pose};
use nalgebra::{Rotation3, Vector3};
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

    /// The closest of `pairs` (a lower bound of each pair's distance, its first and second part)
    /// by `distance`, as a query of every pair in turn would find it (a tie goes to the earlier
    /// pair), with far fewer queries: the pair of smallest bound is measured first, and only a pair
    /// whose bound is below the closest distance so far can be closer.
    fn of<I: Iterator<Item = (f64, usize, usize)>>(
        pairs: impl Fn() -> I,
        distance: impl Fn(usize, usize) -> f64,
    ) -> Closest {
        let Some((_, f0, s0)) = pairs().min_by(|a, b| a.0.total_cmp(&b.0)) else {
            return Closest::NONE;
        };
        let d0 = distance(f0, s0);
        let mut out = Closest::NONE;
        for (bound, first, second) in pairs() {
            if (first, second) == (f0, s0) {
                out.keep(d0, first, second);
            // The margin covers the bound's own rounding (1e-15 m at these sizes).
            } else if bound - 1e-9 < d0.min(out.distance) {
                out.keep(distance(first, second), first, second);
            }
        }
        out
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

    /// A lower bound of the distance between the shapes `self` and `other` hold.
    fn apart(&self, other: &Sphere) -> f64 {
        (self.center - other.center).norm() - self.radius - other.radius
    }

    /// A lower bound of the signed distance between the shape `self` holds and the box `cuboid`
    /// at `pose`: dist(c, box) − r for the sphere's centre c outside the box (no point of the
    /// shape is nearer, and a translation of r − dist along the box's normal at its closest point
    /// separates them, so it bounds the overlap depth too), and −(g + r) for c inside, g its
    /// distance to the nearest face (a translation of g + r along that face's normal separates).
    fn apart_from_box(&self, pose: &Pose, cuboid: &Cuboid) -> f64 {
        let local = pose.rotation.inverse() * (self.center - pose.translation);
        let outside = local.abs() - from_vec(cuboid.half_extents);
        let gap = if outside.max() > 0.0 {
            outside.sup(&Vector3::zeros()).norm()
        } else {
            outside.max()
        };
        gap - self.radius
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
    /// Each support's pose (axis-aligned boxes) and its box.
    supports: Vec<(Pose, Cuboid)>,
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
                        Pose::new(Rotation3::identity(), s.center),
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
    /// pairs whose bounds could be closer than the closest pair found so far (`Closest::of`).
    pub fn at(&self, q: &[JointVector; 2], object: &Pose) -> Clearances {
        let capsules = self.capsules(q);
        let here = RPose::IDENTITY;
        let links = || (0..DOF).flat_map(|j| (0..DOF).map(move |k| (j, k)));
        let arms = Closest::of(
            || {
                links()
                    .filter(|&(j, k)| j + 1 < DOF || k + 1 < DOF)
                    .map(|(j, k)| (capsules[0][j].1.apart(&capsules[1][k].1), j, k))
            },
            |j, k| signed_distance(&here, &capsules[0][j].0, &here, &capsules[1][k].0),
        );
        let box_pose = to_pose(object);
        let supports = &self.supports;
        let per_arm = |i: usize| {
            let arm = &capsules[i];
            let object = Closest::of(
                || (0..DOF - 1).map(|j| (arm[j].1.apart_from_box(object, &self.object), j, 0)),
                |j, _| signed_distance(&here, &arm[j].0, &box_pose, &self.object),
            );
            let supports = Closest::of(
                || {
                    (0..DOF).flat_map(move |j| {
                        (0..supports.len()).map(move |s| {
                            (
                                arm[j].1.apart_from_box(&supports[s].0, &supports[s].1),
                                j,
                                s,
                            )
                        })
                    })
                },
                |j, s| signed_distance(&here, &arm[j].0, &to_pose(&supports[s].0), &supports[s].1),
            );
            (object, supports)
        };
        let [(o1, s1), (o2, s2)] = [0, 1].map(per_arm);
        Clearances {
            arms,
            object: [o1, o2],
            supports: [s1, s2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator of numbers in [-1, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    #[test]
    fn the_culled_search_finds_what_a_query_of_every_pair_finds() {
        let mut rng = Lcg(7);
        for case in 0..2000 {
            let n = 1 + case % 40;
            // Distances on a coarse grid, so that ties are frequent; each bound below its distance.
            let pairs: Vec<(f64, f64)> = (0..n)
                .map(|_| {
                    let d = (rng.next() * 8.0).round() * 0.25;
                    (d - (rng.next() + 1.0) * (case % 3) as f64, d)
                })
                .collect();
            let queries = std::cell::Cell::new(0);
            let found = Closest::of(
                || pairs.iter().enumerate().map(|(k, p)| (p.0, k, case)),
                |k, _| {
                    queries.set(queries.get() + 1);
                    pairs[k].1
                },
            );
            let mut every = Closest::NONE;
            for (k, p) in pairs.iter().enumerate() {
                every.keep(p.1, k, case);
            }
            assert_eq!(found, every, "case {case}");
            assert!(queries.get() <= n);
        }
        assert_eq!(Closest::of(std::iter::empty, |_, _| 0.0), Closest::NONE);
        // One pair touching, every other bounded at least 1 m away: only the first is measured.
        let queries = std::cell::Cell::new(0);
        let found = Closest::of(
            || (0..30).map(|k| (if k == 17 { 0.0 } else { 1.0 + k as f64 }, k, 0)),
            |k, _| {
                queries.set(queries.get() + 1);
                if k == 17 { 0.0 } else { 1.5 + k as f64 }
            },
        );
        assert_eq!((found.distance, found.first, queries.get()), (0.0, 17, 1));
    }

    #[test]
    fn the_box_bound_never_exceeds_parrys_signed_distance() {
        let mut rng = Lcg(11);
        let (mut overlapping, mut inside) = (0, 0);
        for _ in 0..3000 {
            let mut v = || Vector3::new(rng.next(), rng.next(), rng.next());
            let (a, b) = (v() * 1.5, v() * 1.5);
            let half = (v() + Vector3::repeat(1.2)) * 0.5;
            let axis = v();
            let pose = Pose::new(Rotation3::new(axis * 2.0), v() * 0.3);
            let r = 0.05 + 0.1 * (rng.next() + 1.0);
            let cuboid = Cuboid::new(to_vec(&half));
            let capsule = Capsule::new(to_vec(&a), to_vec(&b), r);
            let d = signed_distance(&RPose::IDENTITY, &capsule, &to_pose(&pose), &cuboid);
            let bound = Sphere::capsule(&a, &b, r).apart_from_box(&pose, &cuboid);
            assert!(bound <= d + 1e-12, "bound {bound} above the distance {d}");
            overlapping += usize::from(d < 0.0);
            let centre = (a + b) * 0.5 - pose.translation;
            inside += usize::from((pose.rotation.inverse() * centre).abs() < half);
        }
        assert!(overlapping > 300, "only {overlapping} overlapping cases");
        assert!(
            inside > 100,
            "only {inside} capsules centred inside their box"
        );
    }
}
