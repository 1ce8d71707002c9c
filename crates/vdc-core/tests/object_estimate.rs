//! The object's pose and twist as the controller rebuilds them from the two flanges.
#![allow(missing_docs)]

#[path = "../../model/tests/common/mod.rs"]
mod common;
use common::Rng;
use dualarm_model::{Pose, Twist};
use dualarm_vdc_core::object_controller::{object_from_flanges, orientation_error};
use nalgebra::{Rotation3, Vector3};

/// Flanges placed at {O} ∘ {Ti} and moving with ^{Ti}V = ^O U_Tiᵀ ^O V give back {O}'s pose and
/// twist exactly, with no disagreement; moving one flange by d makes the estimate move by d/2 and
/// the disagreement |d|.
#[test]
fn flanges_of_a_rigid_object_give_back_its_pose_and_twist() {
    let mut rng = Rng(17);
    for _ in 0..20 {
        let object = Pose::new(rng.rotation(), rng.vector(2.0));
        let grasp = [
            Pose::new(rng.rotation(), rng.vector(0.6)),
            Pose::new(rng.rotation(), rng.vector(0.6)),
        ];
        let v = Twist::from_fn(|_, _| rng.uniform(-0.5, 0.5));
        let flange = grasp.map(|g| object.compose(&g));
        let twist = grasp.map(|g| g.u().tr_mul(&v));
        let e = object_from_flanges(&flange, &twist, &grasp);
        assert!((e.position - object.translation).norm() < 1e-12);
        assert!((e.rotation.matrix() - object.rotation.matrix()).norm() < 1e-12);
        assert!((e.twist - v).norm() < 1e-12 * (1.0 + v.norm()));
        assert!(e.disagreement_m < 1e-12 && e.disagreement_rad < 1e-7);

        let d = Vector3::new(0.003, -0.001, 0.002);
        let moved = [
            Pose::new(flange[0].rotation, flange[0].translation + d),
            flange[1],
        ];
        let e = object_from_flanges(&moved, &twist, &grasp);
        assert!((e.position - (object.translation + d * 0.5)).norm() < 1e-12);
        assert!((e.disagreement_m - d.norm()).abs() < 1e-12);
    }
}

/// μ of eq. (16): the vector part of q(^O R_D) with a non-negative scalar: sin(φ/2) times the
/// rotation axis in {O}, for rotations either side of π.
#[test]
fn orientation_error_is_the_half_angle_vector_part() {
    let rotation = Rotation3::from_scaled_axis(Vector3::new(0.3, -0.2, 0.5));
    for angle in [0.1, 1.0, 3.0, 3.3] {
        let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
        // ^W R_D = ^W R_O ^O R_D with ^O R_D a rotation by `angle` about `axis` (in {O}).
        let desired =
            rotation * Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        let mu = orientation_error(&rotation, &desired);
        // q and −q are one rotation; the non-negative scalar picks the angle in [0, π].
        let wrapped = if angle > std::f64::consts::PI {
            angle - 2.0 * std::f64::consts::PI
        } else {
            angle
        };
        let expect = axis * (wrapped / 2.0).sin();
        assert!(
            (mu - expect).norm() < 1e-12,
            "angle {angle}: {mu:?} vs {expect:?}"
        );
    }
}
