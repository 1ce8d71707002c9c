//! The closed loop of the dual-arm experiment: the rigid closed chain of `paper` under PC or CMC.
//!
//! Per 1 ms tick: read the sensors, run the controller, log, hold the commands over one period.
//! The controller sees only the measurements; the log's errors, grasp wrenches and internal
//! wrenches come from the plant's true state.

use crate::ScenarioError;
use crate::closed_loop::{ClosedLoop, RunRecord};
use crate::controller_setup::DualArmController;
use crate::metrics::{TrackingMetrics, tracking_metrics};
use crate::plant_setup::{plant_model, rigid_plant};
use crate::scenario::{ControllerKind, Scenario};
use crate::trajectory::Path;
use dualarm_model::internal_force::{Weight, internal_wrench, net_wrench, optimal_internal_map};
use dualarm_model::spatial::{quaternion_wxyz, rotation_vector};
use dualarm_model::{DOF, Pose};
use dualarm_plant::dynamics::PlantError;
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_vdc_core::cooperative::{CmcController, CmcState};
use dualarm_vdc_core::object_controller::ObjectDesired;
use nalgebra::{Matrix6, Rotation3, SVector};

/// The log's channels: (name, width).
pub const CHANNELS: &[(&str, usize)] = &[
    ("time", 1),
    ("desired_object_position", 3),
    ("desired_object_quaternion", 4),
    ("object_position", 3),
    ("object_quaternion", 4),
    ("estimated_object_position", 3),
    ("estimated_object_quaternion", 4),
    ("estimate_disagreement", 2),
    ("position_error", 3),
    ("orientation_error_deg", 3),
    ("wrist_wrenches", 12),
    ("eta", 6),
    ("eta_opt", 6),
    ("eta_desired", 6),
    ("eta_filtered", 6),
    ("eta_desired_filtered", 6),
    ("object_estimates", 13),
    ("mass_estimate", 1),
    ("payload_mass_estimates", 2),
    ("joint_angles", 2 * DOF),
    ("desired_joint_angles", 2 * DOF),
    ("strokes", 2 * DOF),
    ("pressures", 4 * DOF),
    ("valve_commands", 2 * DOF),
    ("valve_commands_unsaturated", 2 * DOF),
    ("reference_residual", 2),
    ("object_twist", 6),
];

/// The metrics of a dual-arm run beyond the shared tracking metrics (issue 5's definitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualMetrics {
    /// The shared metrics, of {O} against {D}.
    pub tracking: TrackingMetrics,
    /// Largest absolute force component of η − η_opt (N): the internal force beyond the
    /// minimum-contact share.
    pub internal_force_max_n: f64,
    /// Largest absolute moment component of η − η_opt (N·m).
    pub internal_moment_max_nm: f64,
    /// RMS of ‖force part of η − η_opt‖ (N).
    pub internal_force_rms_n: f64,
    /// RMS of ‖moment part of η − η_opt‖ (N·m).
    pub internal_moment_rms_nm: f64,
    /// Largest absolute force component of η (literal eq. 12) (N).
    pub eta_force_max_n: f64,
    /// Largest absolute moment component of η (N·m).
    pub eta_moment_max_nm: f64,
    /// Largest wrist force magnitude over both arms (N).
    pub grasp_force_max_n: f64,
    /// Largest wrist moment magnitude over both arms (N·m).
    pub grasp_moment_max_nm: f64,
    /// CMC: m̂_O at the end (kg).
    pub mass_estimate_final_kg: Option<f64>,
    /// CMC: mean of m̂_O over the last 2 s (kg).
    pub mass_estimate_mean_last2s_kg: Option<f64>,
    /// CMC: (m̂_O(end) − m)/m in percent.
    pub mass_estimate_error_pct: Option<f64>,
    /// CMC: |m̂_O − m|/m ≤ 1.5 % at every tick of the last 2 s.
    pub mass_converged: Option<bool>,
    /// PC: the two arms' payload estimates summed at the end (kg).
    pub payload_mass_estimate_final_kg: Option<f64>,
}

/// The dual-arm closed loop, advanced a chunk of ticks at a time, over any [`Environment`] (this
/// crate's rigid plant unless another is given).
#[derive(Clone, Debug)]
pub struct DualArmRun<E = RigidPlant> {
    plant: E,
    control: DualArmController,
    kind: ControllerKind,
    path: Path,
    duration: f64,
    grasp_u: [Matrix6<f64>; 2],
    /// N of eq. (26) for the scenario's W_η: η_opt = N ^O F*.
    eta_opt_map: Matrix6<f64>,
    link_mass_nominal: [f64; 2],
    object_mass: f64,
    record: RunRecord,
}

impl DualArmRun {
    /// The run a scenario describes, with the controller `kind` (the scenario's when `None`);
    /// `pc` or `cmc`; the plant is the rigid closed chain at rest at the path's start.
    pub fn new(scenario: &Scenario, kind: Option<ControllerKind>) -> Result<Self, ScenarioError> {
        Self::with_environment(scenario, kind, rigid_plant(scenario)?)
    }
}

impl<E: Environment + Send> DualArmRun<E> {
    /// The run a scenario describes over `plant`, which must hold the scenario's arms and object
    /// at rest at the path's start (the controllers start from its first measurements). The
    /// controllers' nominal models come from the scenario, never from the plant.
    pub fn with_environment(
        scenario: &Scenario,
        kind: Option<ControllerKind>,
        plant: E,
    ) -> Result<Self, ScenarioError> {
        let s = &scenario.spec;
        let kind = kind.unwrap_or(s.controller.kind);
        let model = plant_model(scenario)?;
        let c = &s.controller;
        let m = plant.measurements();
        let control = DualArmController::from_model(&model, c, kind, &[m.arm(0), m.arm(1)])?;
        let dt = model.settings.control_period;
        let grasp = [model.object.grasp_left, model.object.grasp_right];
        let arms = &model.arms;
        let object_mass = model.object.body.mass;
        let nominal = c.uncertainty.inertia;
        let grasp_u = grasp.map(|g| g.u());
        let weight = Weight::from_diagonal(&SVector::<f64, 12>::from(c.object.weight));
        let eta_opt_map =
            optimal_internal_map(&grasp_u[0], &grasp_u[1], &weight).ok_or_else(|| {
                ScenarioError::new(
                    "controller.object.weight",
                    "W_eta must be symmetric positive definite",
                )
            })?;
        Ok(Self {
            link_mass_nominal: [0, 1].map(|i| nominal * arms[i].model.links[DOF - 1].body.mass),
            plant,
            control,
            kind,
            path: Path::from_spec(&s.trajectory)?,
            duration: s.trajectory.duration,
            grasp_u,
            eta_opt_map,
            object_mass,
            record: RunRecord::new(CHANNELS, s.trajectory.duration, dt)?,
        })
    }

    /// The CMC controller and its current state (None for PC).
    pub fn cmc(&self) -> Option<(&CmcController, &CmcState)> {
        match &self.control {
            DualArmController::Cmc(c, s) => Some((c, s)),
            DualArmController::Pc(..) => None,
        }
    }

    /// The controller kind in effect.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The plant.
    pub fn plant(&self) -> &E {
        &self.plant
    }

    /// The ramp of the path's velocity step (s; 0 keeps the paper's step), for the report.
    pub fn ramp_in_s(&self) -> f64 {
        self.path.ramp_in_s()
    }

    /// The true object mass (kg).
    pub fn object_mass(&self) -> f64 {
        self.object_mass
    }

    /// The metrics of the ticks run so far (the step window is the half second after the hold;
    /// the mass convergence window the last 2 s of the scenario).
    pub fn metrics(&self) -> Option<DualMetrics> {
        let h = self.path.motion_start();
        let tracking = tracking_metrics(&self.record.log, (h, h + 0.5))?;
        let log = &self.record.log;
        let n = log.rows();
        let norms = |name: &str, offset: usize, minus: Option<&str>| -> Vec<f64> {
            let a = &log.channel(name).expect("declared").data;
            let b = minus.map(|m| &log.channel(m).expect("declared").data);
            let w = a.len() / n;
            (0..n)
                .map(|k| {
                    (0..3)
                        .map(|c| {
                            let i = k * w + offset + c;
                            let v = a[i] - b.map_or(0.0, |b| b[i]);
                            v * v
                        })
                        .sum::<f64>()
                        .sqrt()
                })
                .collect()
        };
        let max = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(*x));
        // The shared `_max_` rule: the largest absolute x, y, z component over the run.
        let component_max = |name: &str, offset: usize, minus: Option<&str>| -> f64 {
            let a = &log.channel(name).expect("declared").data;
            let b = minus.map(|m| &log.channel(m).expect("declared").data);
            let w = a.len() / n;
            (0..n)
                .flat_map(|k| (0..3).map(move |c| k * w + offset + c))
                .map(|i| (a[i] - b.map_or(0.0, |b| b[i])).abs())
                .fold(0.0, f64::max)
        };
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let internal_force = norms("eta", 0, Some("eta_opt"));
        let internal_moment = norms("eta", 3, Some("eta_opt"));
        let grasp_force =
            max(&norms("wrist_wrenches", 0, None)).max(max(&norms("wrist_wrenches", 6, None)));
        let grasp_moment =
            max(&norms("wrist_wrenches", 3, None)).max(max(&norms("wrist_wrenches", 9, None)));
        let time = &log.channel("time").expect("declared").data;
        let end = self.duration;
        let mut out = DualMetrics {
            tracking,
            internal_force_max_n: component_max("eta", 0, Some("eta_opt")),
            internal_moment_max_nm: component_max("eta", 3, Some("eta_opt")),
            internal_force_rms_n: rms(&internal_force),
            internal_moment_rms_nm: rms(&internal_moment),
            eta_force_max_n: component_max("eta", 0, None),
            eta_moment_max_nm: component_max("eta", 3, None),
            grasp_force_max_n: grasp_force,
            grasp_moment_max_nm: grasp_moment,
            mass_estimate_final_kg: None,
            mass_estimate_mean_last2s_kg: None,
            mass_estimate_error_pct: None,
            mass_converged: None,
            payload_mass_estimate_final_kg: None,
        };
        match self.kind {
            ControllerKind::Cmc => {
                let mass = &log.channel("mass_estimate").expect("declared").data;
                let last: Vec<f64> = time
                    .iter()
                    .zip(mass)
                    .filter(|(t, _)| **t >= end - 2.0)
                    .map(|(_, m)| *m)
                    .collect();
                let m = self.object_mass;
                let final_mass = mass[n - 1];
                out.mass_estimate_final_kg = Some(final_mass);
                out.mass_estimate_mean_last2s_kg =
                    (!last.is_empty()).then(|| last.iter().sum::<f64>() / last.len() as f64);
                out.mass_estimate_error_pct = Some(100.0 * (final_mass - m) / m);
                out.mass_converged =
                    Some(self.finished() && last.iter().all(|x| (x - m).abs() / m <= 0.015));
            }
            _ => {
                let p = log.row("payload_mass_estimates", n - 1).expect("declared");
                out.payload_mass_estimate_final_kg = Some(p[0] + p[1]);
            }
        }
        Some(out)
    }
}

impl<E: Environment + Send> ClosedLoop for DualArmRun<E> {
    fn tick(&mut self) -> Result<(), PlantError> {
        let t = self.plant.time();
        let m = self.plant.measurements();
        let ms = [m.arm(0), m.arm(1)];
        let p = self.path.at(t);
        let desired = ObjectDesired {
            position: p.position,
            velocity: p.velocity,
            acceleration: p.acceleration,
            rotation: Rotation3::identity(),
        };
        let out = self.control.tick(&ms, &desired);
        let truth = self.plant.state();
        let object = Pose::new(
            truth.object.orientation.to_rotation_matrix(),
            truth.object.position,
        );
        let dp = desired.position - object.translation;
        let dr =
            rotation_vector(&(desired.rotation * object.rotation.inverse())).map(f64::to_degrees);
        let [f1, f2] = self.plant.grasp_wrenches();
        let (u1, u2) = (&self.grasp_u[0], &self.grasp_u[1]);
        let eta = internal_wrench(u1, u2, &f1, &f2);
        let net = net_wrench(u1, u2, &f1, &f2);
        let eta_opt = self.eta_opt_map * net;
        let (object_estimates, mass, payloads) = match &self.control {
            DualArmController::Pc(_, s) => (
                [f64::NAN; 13],
                f64::NAN,
                [0, 1].map(|i| s.arms[i].bodies[DOF - 1][0] - self.link_mass_nominal[i]),
            ),
            DualArmController::Cmc(_, s) => {
                let mut th = [0.0; 13];
                th.copy_from_slice(s.object.estimate.as_slice());
                (th, s.object.estimate[0], [f64::NAN; 2])
            }
        };
        let log = &mut self.record.log;
        log.push(0, &[t]);
        log.push(1, desired.position.as_slice());
        log.push(2, &quaternion_wxyz(&desired.rotation));
        log.push(3, object.translation.as_slice());
        log.push(4, &quaternion_wxyz(&object.rotation));
        log.push(5, out.object_position.as_slice());
        log.push(6, &out.object_quaternion);
        log.push(7, &[out.disagreement.0, out.disagreement.1]);
        log.push(8, dp.as_slice());
        log.push(9, dr.as_slice());
        log.push(10, f1.as_slice());
        log.push(10, f2.as_slice());
        log.push(11, eta.as_slice());
        log.push(12, eta_opt.as_slice());
        log.push(13, out.object.eta_desired.as_slice());
        log.push(14, out.object.eta_filtered.as_slice());
        log.push(15, out.object.eta_desired_filtered.as_slice());
        log.push(16, &object_estimates);
        log.push(17, &[mass]);
        log.push(18, &payloads);
        for i in 0..2 {
            log.push(19, truth.arms[i].q.as_slice());
        }
        for a in &out.arms {
            log.push(20, a.desired_angles.as_slice());
        }
        for arm in &ms {
            log.push(21, &arm.strokes);
        }
        for arm in &ms {
            log.push(22, arm.pressures.as_flattened());
        }
        for a in &out.arms {
            log.push(23, &a.commands);
        }
        for a in &out.arms {
            log.push(24, &a.commands_unsaturated);
        }
        log.push(
            25,
            &[
                out.arms[0].reference_residual,
                out.arms[1].reference_residual,
            ],
        );
        log.push(26, truth.object.twist.as_slice());
        log.end_row();
        self.plant.step(&out.commands())
    }

    fn record(&self) -> &RunRecord {
        &self.record
    }

    fn record_mut(&mut self) -> &mut RunRecord {
        &mut self.record
    }
}
