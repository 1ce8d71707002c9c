//! The constant description of the dual-arm environment: two arms with their actuators, the
//! object, and the integrator settings. Built from a scenario by `dualarm-sim`.

use dualarm_model::machine::{ArmSetup, ObjectModel};
use nalgebra::{Vector3, Vector6};

/// Integrator and closure settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantSettings {
    /// Control period over which commands are held (s).
    pub control_period: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    /// Baumgarte natural frequency ω (rad/s).
    pub baumgarte_omega: f64,
    /// Baumgarte damping ratio ζ.
    pub baumgarte_zeta: f64,
    /// Initial pressures: the chamber against the load at this fraction of the supply pressure.
    pub low_side_fraction: f64,
}

/// How the flanges hold the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grasp {
    /// Welded: a holonomic closure whose Lagrange multipliers are the grasp wrenches.
    Rigid,
    /// A 6-DoF spring–damper per wrist on the flange's pose error against {Ti} (in {Ti} axes):
    /// F_i = K e_i + D ė_i. Valid for small deflections.
    Compliant {
        /// Stiffness K (diagonal: N/m, N·m/rad).
        stiffness: Vector6<f64>,
        /// Damping D (diagonal: N·s/m, N·m·s/rad).
        damping: Vector6<f64>,
    },
}

/// The whole dual-arm environment.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantModel {
    /// Arm 1 (left, {T1}) and arm 2 (right, {T2}).
    pub arms: [ArmSetup; 2],
    /// The object.
    pub object: ObjectModel,
    /// The grasp model.
    pub grasp: Grasp,
    /// Integrator and closure settings.
    pub settings: PlantSettings,
}

impl PlantModel {
    /// Gravitational acceleration in world axes (m/s²): the world's, which the arm models carry.
    pub fn gravity(&self) -> Vector3<f64> {
        self.arms[0].model.gravity
    }

    /// Sets the world's gravity (in both arm models).
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        for arm in &mut self.arms {
            arm.model.gravity = g;
        }
    }
}
