//! Kinematics and dynamics of `ArmModel` on random arms: Jacobians against finite differences,
//! inverse dynamics against the mass matrix, energy, and the closed triangle of each cylinder.
#![allow(missing_docs)]

use dualarm_model::arm_model::BODIES;
use dualarm_model::body_tree::Coordinate;
use dualarm_model::triangle::TriangleState;
use dualarm_model::{DOF, JointVector, Pose};
use nalgebra::{Matrix3, Rotation3, Vector3};

mod common;
use common::{Rng, random_arm};

/// Rotation vector of R_b R_aᵀ (world axes) for small rotations, from the skew part: exact to
/// third order, where an arccos of the trace would lose half the digits.
fn rotation_difference(a: &Rotation3<f64>, b: &Rotation3<f64>) -> Vector3<f64> {
    let d = (b * a.inverse()).into_inner();
    0.5 * Vector3::new(
        d[(2, 1)] - d[(1, 2)],
        d[(0, 2)] - d[(2, 0)],
        d[(1, 0)] - d[(0, 1)],
    )
}

#[test]
fn world_jacobian_matches_finite_differences_of_the_flange_pose() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let q = Rng(seed + 100).joints(1.5);
        let j = arm.jacobian_world(&q);
        let h = 1e-6;
        for k in 0..DOF {
            let mut dq = JointVector::zeros();
            dq[k] = h;
            let (p, m) = (arm.flange_pose(&(q + dq)), arm.flange_pose(&(q - dq)));
            let v = (p.translation - m.translation) / (2.0 * h);
            let w = rotation_difference(&m.rotation, &p.rotation) / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (j[(r, k)] - v[r]).abs() < 1e-7,
                    "seed {seed} v row {r} col {k}"
                );
                assert!(
                    (j[(r + 3, k)] - w[r]).abs() < 1e-7,
                    "seed {seed} ω row {r} col {k}: {} vs {}",
                    j[(r + 3, k)],
                    w[r]
                );
            }
        }
        // The flange-axes Jacobian is the world one with both halves rotated back.
        let r = *arm.flange_pose(&q).rotation.matrix();
        let jf = arm.jacobian_flange(&q);
        for k in 0..DOF {
            let vf = r * Vector3::new(jf[(0, k)], jf[(1, k)], jf[(2, k)]);
            let wf = r * Vector3::new(jf[(3, k)], jf[(4, k)], jf[(5, k)]);
            assert!((vf - Vector3::new(j[(0, k)], j[(1, k)], j[(2, k)])).norm() < 1e-12);
            assert!((wf - Vector3::new(j[(3, k)], j[(4, k)], j[(5, k)])).norm() < 1e-12);
        }
    }
}

#[test]
fn inverse_dynamics_is_mass_matrix_times_acceleration_plus_bias() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let mut rng = Rng(seed + 7);
        let (q, qd, qdd) = (rng.joints(1.5), rng.joints(1.0), rng.joints(2.0));
        for cylinders in [true, false] {
            let m = arm.mass_matrix(&q, cylinders);
            assert!((m - m.transpose()).norm() < 1e-9 * m.norm());
            assert!(m.cholesky().is_some(), "M must be positive definite");
            let lhs = arm.inverse_dynamics(&q, &qd, &qdd, cylinders)
                - arm.inverse_dynamics(&q, &qd, &JointVector::zeros(), cylinders);
            let rhs = m * qdd;
            assert!((lhs - rhs).norm() < 1e-9 * rhs.norm(), "seed {seed}");
        }
        // The cylinder bodies add mass.
        let extra = arm.mass_matrix(&q, true) - arm.mass_matrix(&q, false);
        assert!(extra.norm() > 1.0);
    }
}

/// Power balance along a trajectory: d/dt(½ q̇ᵀ M q̇) = q̇ᵀ (τ − G). This checks the velocity-product
/// terms of the bias h(q, q̇), which the previous test cancels out.
#[test]
fn kinetic_energy_rate_equals_the_power_of_the_non_gravity_torques() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let mut rng = Rng(seed + 11);
        let (q0, qd0, qdd) = (rng.joints(1.5), rng.joints(1.0), rng.joints(2.0));
        let state = |t: f64| (q0 + qd0 * t + qdd * (0.5 * t * t), qd0 + qdd * t);
        let energy = |t: f64| {
            let (q, qd) = state(t);
            0.5 * qd.dot(&(arm.mass_matrix(&q, true) * qd))
        };
        let h = 1e-5;
        let de = (energy(h) - energy(-h)) / (2.0 * h);
        let (q, qd) = state(0.0);
        let power =
            qd.dot(&(arm.inverse_dynamics(&q, &qd, &qdd, true) - arm.gravity_torques(&q, true)));
        assert!(
            (de - power).abs() < 1e-6 * power.abs().max(1.0),
            "seed {seed}: {de} vs {power}"
        );
    }
}

#[test]
fn each_rod_frame_sits_on_its_rod_pin_and_the_triangle_rates_match_finite_differences() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let q = Rng(seed + 3).joints(1.5);
        let poses = arm.body_poses(&q);
        for (i, c) in arm.cylinders.iter().enumerate() {
            let rod = poses[DOF + 2 * i + 1];
            let pin_on_link = poses[c.joint].transform_point(&c.triangle.rod_pin);
            assert!(
                (rod.translation - pin_on_link).norm() < 1e-12,
                "loop {i} does not close"
            );
            let h = 1e-5;
            let at = |x: f64| c.triangle.at(x);
            let (p, m, s) = (at(q[c.joint] + h), at(q[c.joint] - h), at(q[c.joint]));
            // The barrel angle is kept as its direction: ψ = atan2(sin, cos) for the difference.
            let angle = |t: &TriangleState| Coordinate {
                value: t.angle.value(),
                d1: t.angle.d1,
                d2: t.angle.d2,
            };
            for (name, f, fp, fm) in [
                ("length", s.length, p.length, m.length),
                ("angle", angle(&s), angle(&p), angle(&m)),
            ] {
                assert!(
                    ((fp.value - fm.value) / (2.0 * h) - f.d1).abs() < 1e-8,
                    "{name}'"
                );
                assert!(
                    ((fp.d1 - fm.d1) / (2.0 * h) - f.d2).abs() < 1e-7,
                    "{name}''"
                );
            }
            assert!(
                (s.angle.cos.hypot(s.angle.sin) - 1.0).abs() < 1e-15,
                "the barrel direction is a unit vector"
            );
        }
    }
}

#[test]
fn cylinder_body_energy_from_finite_differences_of_its_pose() {
    let arm = random_arm(42);
    let mut rng = Rng(9);
    let (q, qd) = (rng.joints(1.5), rng.joints(1.0));
    let h = 1e-6;
    let (plus, minus) = (arm.body_poses(&(q + qd * h)), arm.body_poses(&(q - qd * h)));
    let motion = arm.motion(&q, &qd, &JointVector::zeros());
    let poses = arm.body_poses(&q);
    for b in 0..BODIES {
        let r = poses[b].rotation;
        let v_world = (plus[b].translation - minus[b].translation) / (2.0 * h);
        let w_world = rotation_difference(&minus[b].rotation, &plus[b].rotation) / (2.0 * h);
        let (v, w) = (r.inverse() * v_world, r.inverse() * w_world);
        let twist = nalgebra::Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let body = &arm.bodies()[b].inertia;
        let fd = body.kinetic_energy(&twist);
        let exact = body.kinetic_energy(&motion.tree.twist[b]);
        assert!(
            (fd - exact).abs() < 1e-6 * exact.max(1e-3),
            "body {b}: {fd} vs {exact}"
        );
    }
}

/// G(q) is the gradient of the potential energy Σ_b m_b g_up · p_b (centres of mass in the world).
#[test]
fn gravity_torques_are_the_gradient_of_the_potential_energy() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let q = Rng(seed + 5).joints(1.5);
        let potential = |q: &JointVector| -> f64 {
            let poses = arm.body_poses(q);
            (0..BODIES)
                .map(|b| {
                    let body = &arm.bodies()[b].inertia;
                    -body.mass * arm.gravity.dot(&poses[b].transform_point(&body.com))
                })
                .sum()
        };
        let g = arm.gravity_torques(&q, true);
        let h = 1e-6;
        for k in 0..DOF {
            let mut dq = JointVector::zeros();
            dq[k] = h;
            let fd = (potential(&(q + dq)) - potential(&(q - dq))) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-5 * g.norm(),
                "seed {seed} joint {k}: {fd} vs {}",
                g[k]
            );
        }
    }
}

/// The mirrored arm: every frame right-handed, FK_right(−q) = S FK_left(q) S for every body, and
/// the same dynamics (the mirror image of a motion needs the mirrored torques, −τ).
#[test]
fn mirrored_arm_is_the_mirror_image_frame_by_frame() {
    let left = random_arm(77);
    let right = left.mirrored();
    let s = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
    let mut rng = Rng(5);
    for _ in 0..5 {
        let (q, qd, qdd) = (rng.joints(1.5), rng.joints(1.0), rng.joints(2.0));
        let (pl, pr) = (left.body_poses(&q), right.body_poses(&(-q)));
        for b in 0..BODIES {
            assert!((pr[b].rotation.matrix().determinant() - 1.0).abs() < 1e-12);
            assert!(
                (pr[b].translation - s * pl[b].translation).norm() < 1e-12,
                "body {b}"
            );
            let expect = s * pl[b].rotation.matrix() * s;
            let got = if b < DOF {
                *pr[b].rotation.matrix()
            } else {
                // Cylinder frames are turned by π about z (see ArmModel::mirrored).
                pr[b].rotation.matrix() * Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0))
            };
            assert!((got - expect).norm() < 1e-12, "body {b}");
        }
        let fl = left.flange_pose(&q).to_homogeneous();
        let fr = right.flange_pose(&(-q)).to_homogeneous();
        let s4 = nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::new(-1.0, 1.0, 1.0, 1.0));
        assert!((fr - s4 * fl * s4).norm() < 1e-12);
        let tl = left.inverse_dynamics(&q, &qd, &qdd, true);
        let tr = right.inverse_dynamics(&(-q), &(-qd), &(-qdd), true);
        assert!((tr + tl).norm() < 1e-9 * tl.norm());
    }
}

/// `terms` agrees with the separate algorithms, and J̇q̇ with a finite difference of J q̇.
#[test]
fn simulator_terms_agree_with_the_separate_algorithms() {
    let arm = random_arm(21);
    let mut rng = Rng(4);
    let (q, qd) = (rng.joints(1.5), rng.joints(1.0));
    let t = arm.terms(&q, &qd);
    assert!((t.mass - arm.mass_matrix(&q, true)).norm() < 1e-12 * t.mass.norm());
    let zero = JointVector::zeros();
    assert!((t.bias - arm.inverse_dynamics(&q, &qd, &zero, true)).norm() < 1e-12 * t.bias.norm());
    assert!((t.jacobian - arm.jacobian_flange(&q)).norm() < 1e-12);
    assert!((t.flange_twist - t.jacobian * qd).norm() < 1e-12);
    // Along q(t) = q + q̇ t the flange twist in flange axes changes at J̇ q̇ (q̈ = 0).
    let h = 1e-6;
    let twist = |s: f64| arm.jacobian_flange(&(q + qd * s)) * qd;
    let fd = (twist(h) - twist(-h)) / (2.0 * h);
    assert!((fd - t.flange_bias_acceleration).norm() < 1e-6 * fd.norm().max(1.0));
}

/// The lumped arm (the MJCF export's) at its posture: the barrels and rods sit where they are,
/// so the total mass, the potential energy and the flange pose are the exact arm's. Its mass
/// matrix and gravity torques differ: a barrel turns about its pin as its joint moves, which
/// a barrel welded to its link does not, so the Jacobians of those bodies differ.
#[test]
fn the_lumped_arm_keeps_mass_and_potential_energy_at_its_posture() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let q = Rng(seed + 300).joints(1.0);
        let lumped = arm.lumped(&q);
        // Mass and potential energy −Σ m g·c over every body (links, barrels, rods) at `q`.
        let mass_and_energy = |a: &dualarm_model::arm_model::ArmModel, q: &JointVector| {
            let poses = a.body_poses(q);
            a.bodies()
                .iter()
                .zip(&poses)
                .fold((0.0, 0.0), |(m, v), (b, p)| {
                    let c = p.rotation * b.inertia.com + p.translation;
                    (m + b.inertia.mass, v - b.inertia.mass * a.gravity.dot(&c))
                })
        };
        let ((m, v), (ml, vl)) = (mass_and_energy(&arm, &q), mass_and_energy(&lumped, &q));
        assert!((m - ml).abs() < 1e-12 * m, "seed {seed}");
        assert!(
            (v - vl).abs() < 1e-10 * v.abs().max(1.0),
            "seed {seed}: {v} {vl}"
        );
        assert!(
            lumped
                .cylinders
                .iter()
                .all(|c| c.barrel.mass == 0.0 && c.rod.mass == 0.0)
        );
        // Away from the posture the welded barrels sit elsewhere: the energies part.
        let other = q + JointVector::from_element(0.3);
        let away = mass_and_energy(&arm, &other).1 - mass_and_energy(&lumped, &other).1;
        assert!(away.abs() > 1e-6, "seed {seed}");
        let mm = lumped.mass_matrix(&q, true);
        assert!((mm - mm.transpose()).norm() < 1e-12 * mm.norm());
        assert!(mm.cholesky().is_some());
        let (f, fl) = (arm.flange_pose(&q), lumped.flange_pose(&q));
        assert!((f.translation - fl.translation).norm() < 1e-15);
    }
}

#[test]
fn a_wrench_moved_to_the_parent_is_u_times_it_and_keeps_the_virtual_power() {
    use dualarm_model::body_tree::{twist_in_frame, wrench_to_parent};
    use dualarm_model::spatial::join;
    let mut rng = Rng(17);
    for _ in 0..50 {
        let pose = Pose::new(rng.rotation(), rng.vector(2.0));
        let f = join(&rng.vector(500.0), &rng.vector(300.0));
        let v = join(&rng.vector(1.0), &rng.vector(1.0));
        let moved = wrench_to_parent(&pose, &f);
        assert!((moved - pose.u() * f).norm() < 1e-12 * f.norm());
        // ^A V · ^A F = ^B V · ^B F: the same motion and wrench seen at either frame.
        let power = twist_in_frame(&pose, &v).dot(&f);
        assert!((v.dot(&moved) - power).abs() < 1e-11 * f.norm());
    }
}

/// `arm` with every link's placement turned by multiples of 90° about its axes (as the shipped
/// arms' are), the translations kept.
fn quarter_turned(arm: &dualarm_model::ArmModel, seed: u64) -> dualarm_model::ArmModel {
    let mut rng = Rng(seed);
    let mut links = arm.links;
    for link in &mut links {
        let mut turn = || (rng.uniform(0.0, 4.0).floor()) * std::f64::consts::FRAC_PI_2;
        link.placement.rotation = Rotation3::from_euler_angles(turn(), turn(), turn());
    }
    dualarm_model::ArmModel::new(arm.base, links, arm.flange, arm.cylinders, arm.gravity).unwrap()
}

/// Two arms of one tree structure take one pass of the position work and of the RNEA side by
/// side, each arm's results its own calls' bit for bit: unlike random arms (general placements),
/// and quarter-turned arms with their mirror images (the signed permutations' signs differ). Arms
/// whose cylinders sit on other joints have another structure and are not paired.
#[test]
fn side_by_side_terms_are_each_arms_own_bit_for_bit() {
    use dualarm_model::ArmModel;
    use dualarm_model::arm_model::{
        ArmPositions, ArmRateTerms, PairPositionScratch, PairVelocityScratch,
    };
    let bits = |v: &mut dyn Iterator<Item = f64>| v.map(f64::to_bits).collect::<Vec<_>>();
    let positions_bits = |p: &ArmPositions| {
        bits(
            &mut p
                .mass()
                .iter()
                .chain(p.jacobian.iter())
                .chain(p.flange_pose.rotation.matrix().iter())
                .chain(p.flange_pose.translation.iter())
                .copied(),
        )
    };
    let terms_bits = |t: &ArmRateTerms| {
        bits(
            &mut t
                .bias
                .iter()
                .chain(t.flange_twist.iter())
                .chain(t.flange_bias_acceleration.iter())
                .copied(),
        )
    };
    let mut scratch = PairPositionScratch::default();
    let mut velocities = PairVelocityScratch::default();
    for seed in 1..6 {
        let turned = quarter_turned(&random_arm(seed), seed + 300);
        for (name, arms) in [
            ("random", [random_arm(seed), random_arm(seed + 50)]),
            (
                "quarter-turned and mirrored",
                [turned.clone(), turned.mirrored()],
            ),
        ] {
            let pair = ArmModel::side_by_side([&arms[0], &arms[1]]).expect("one structure");
            let mut rng = Rng(seed + 200);
            let (q, qd) = (
                [rng.joints(1.5), rng.joints(1.5)],
                [rng.joints(2.0), rng.joints(2.0)],
            );
            let (mut both, mut own) = (
                [0, 1].map(|_| ArmPositions::default()),
                [0, 1].map(|_| ArmPositions::default()),
            );
            // Twice through one scratch: nothing of the first pass may leak into the second.
            for _ in 0..2 {
                let [a, b] = &mut both;
                pair.positions([&q[1], &q[0]], [a, b], &mut scratch);
                let [a, b] = &mut both;
                pair.positions([&q[0], &q[1]], [a, b], &mut scratch);
            }
            for i in 0..2 {
                arms[i].positions(&q[i], &mut own[i]);
                assert_eq!(
                    positions_bits(&both[i]),
                    positions_bits(&own[i]),
                    "{name} {seed}, arm {i}"
                );
            }
            // Twice through one scratch, as the positions.
            pair.rate_terms([&both[1], &both[0]], [&qd[1], &qd[0]], &mut velocities);
            let terms = pair.rate_terms([&both[0], &both[1]], [&qd[0], &qd[1]], &mut velocities);
            for i in 0..2 {
                let t = arms[i].rate_terms(&own[i], &qd[i]);
                assert_eq!(
                    terms_bits(&terms[i]),
                    terms_bits(&t),
                    "{name} {seed}, arm {i}"
                );
                assert!(t.bias.norm() > 1.0, "{name} {seed}: a bias to compare");
            }
        }
    }
    let mut other = random_arm(7);
    other.cylinders[0].joint = 2;
    let moved = ArmModel::new(
        other.base,
        other.links,
        other.flange,
        other.cylinders,
        other.gravity,
    )
    .unwrap();
    assert!(ArmModel::side_by_side([&random_arm(7), &moved]).is_none());
    // A general placement where the other arm has a quarter turn is another structure too.
    let turned = quarter_turned(&random_arm(8), 9);
    assert!(ArmModel::side_by_side([&random_arm(8), &turned]).is_none());
}
