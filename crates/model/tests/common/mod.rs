//! Random arms for the integration tests.
#![allow(dead_code)]

use dualarm_model::arm_model::CYLINDERS;
use dualarm_model::spatial::Pose;
use dualarm_model::triangle::Triangle;
use dualarm_model::{ArmModel, Cylinder, JointVector, Link, RigidBody};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// xorshift64*: deterministic random numbers without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    pub fn vector(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(-s, s),
            self.uniform(-s, s),
            self.uniform(-s, s),
        )
    }
    pub fn rotation(&mut self) -> Rotation3<f64> {
        Rotation3::from_scaled_axis(self.vector(2.0))
    }
    pub fn body(&mut self) -> RigidBody {
        let r = self.rotation();
        let d = Matrix3::from_diagonal(&Vector3::new(
            self.uniform(0.5, 3.0),
            self.uniform(0.5, 3.0),
            self.uniform(0.5, 3.0),
        ));
        RigidBody {
            mass: self.uniform(5.0, 60.0),
            com: self.vector(0.4),
            inertia: r * d * r.transpose(),
        }
    }
    pub fn joints(&mut self, s: f64) -> JointVector {
        JointVector::from_fn(|_, _| self.uniform(-s, s))
    }
}

pub fn random_arm(seed: u64) -> ArmModel {
    let mut rng = Rng(seed);
    let links = std::array::from_fn(|_| Link {
        placement: Pose::new(rng.rotation(), rng.vector(0.6)),
        body: rng.body(),
        lower: -3.0,
        upper: 3.0,
    });
    let cylinders: [Cylinder; CYLINDERS] = std::array::from_fn(|i| {
        let z = rng.uniform(-0.1, 0.1);
        Cylinder {
            joint: 1 + 2 * i,
            triangle: Triangle {
                barrel_pin: Vector3::new(rng.uniform(0.5, 0.9), rng.uniform(-0.2, 0.2), z),
                rod_pin: Vector3::new(rng.uniform(-0.1, 0.1), rng.uniform(0.2, 0.4), z),
            },
            length_at_zero_stroke: 0.5,
            barrel: rng.body(),
            rod: rng.body(),
        }
    });
    let base = Pose::new(rng.rotation(), rng.vector(1.0));
    let flange = Pose::new(rng.rotation(), rng.vector(0.3));
    ArmModel::new(
        base,
        links,
        flange,
        cylinders,
        Vector3::new(0.0, 0.0, -9.81),
    )
    .unwrap()
}
