//! Bindings of scenarios and arm models (`dualarm.Scenario`, `dualarm.ArmModel`).

use crate::convert::{self, dict, joints, matrix, poses, rows, vector};
use crate::scenario_error;
use dualarm_fmi::{Fmu, Role};
use dualarm_model::arm_model::Cylinder;
use dualarm_model::body_tree::Coordinate;
use dualarm_model::machine::{ArmSetup, Drive};
use dualarm_model::{DOF, JointVector, Pose};
use dualarm_sim::design_report::{ArmReport, DesignReport};
use dualarm_sim::scenario::show::annotated;
use dualarm_sim::setup::Setup;
use dualarm_sim::{Scenario, ScenarioError};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A validated scenario: the machine, the object, the path, the controller's gains and the
/// sensors, each number from a TOML file.
///
/// Load one with `Scenario.load("paper")` (a built-in; `Scenario.builtin_names()` lists them,
/// as does `dualarm scenarios`) or `Scenario.load("my.toml")` (a file, which may start with
/// `extends = "paper"` and change only what differs). Change keys with
/// `s.with_overrides({"object.mass": 480.0, "arm.joints[1].link.mass": 30.0})`, which validates
/// again and names any bad key. `Scenario.annotated("paper")` shows the resolved keys with units
/// and sources; `dualarm keys` and docs/scenario-reference.md list every key. Save one with
/// `Path("my.toml").write_text(s.to_toml())`; `Scenario.from_toml(text)` reads it back.
#[pyclass(name = "Scenario", module = "dualarm._core", frozen)]
pub(crate) struct PyScenario {
    /// The scenario, built once: its runs, plants and reports read it.
    setup: Setup,
}

impl PyScenario {
    /// The validated Rust scenario.
    pub(crate) fn inner(&self) -> &Scenario {
        self.setup.scenario()
    }

    /// What the scenario builds.
    pub(crate) fn setup(&self) -> &Setup {
        &self.setup
    }

    fn built(scenario: Result<Scenario, ScenarioError>) -> PyResult<Self> {
        scenario
            .and_then(Setup::of)
            .map(|setup| Self { setup })
            .map_err(scenario_error)
    }
}

#[pymethods]
impl PyScenario {
    /// A built-in scenario by name, or a TOML file by path.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: &str) -> PyResult<Self> {
        py.detach(|| Self::built(Scenario::load(name_or_path)))
    }

    /// A scenario from TOML text (a relative `extends` path is taken from the working directory).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Self::built(Scenario::from_toml(text, None))
    }

    /// Names of the built-in scenarios.
    #[staticmethod]
    fn builtin_names() -> Vec<&'static str> {
        Scenario::builtin_names()
    }

    /// The scenario's name (`meta.name`).
    #[getter]
    fn name(&self) -> String {
        self.inner().spec.meta.name.clone()
    }

    /// Its one-line description (`meta.description`).
    #[getter]
    fn description(&self) -> String {
        self.inner().spec.meta.description.clone()
    }

    /// The merged scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner().to_toml()
    }

    /// The controller kind the scenario names (`controller.kind`).
    #[getter]
    fn controller_kind(&self) -> &str {
        &self.inner().spec.controller.kind
    }

    /// The sensors' noise seed (`sensors.seed`).
    #[getter]
    fn seed(&self) -> u64 {
        self.inner().spec.sensors.seed
    }

    /// When the path's motion starts (s): the circle's `trajectory.hold`, or the first waypoint's
    /// time. The metrics' step window is the half second after it.
    #[getter]
    fn motion_start(&self) -> PyResult<f64> {
        Ok(self.setup.path().motion_start())
    }

    /// A copy with entries replaced by dotted keys (`{"object.mass": 480.0}`), validated again;
    /// a `ValueError` names any key that is unknown, of the wrong type or out of range.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::built(self.inner().with_overrides(&override_pairs(overrides)?))
    }

    /// The built-in scenario or file `name_or_path`, `extends` applied and `overrides` (dotted
    /// keys, as `with_overrides`) set, as TOML text: every key with its unit and the comment of
    /// the file that set it (the built-ins give each number's source there), the keys left at
    /// their defaults listed at the end. The text loads back as the same scenario.
    #[staticmethod]
    #[pyo3(signature = (name_or_path, overrides = None))]
    fn annotated(name_or_path: &str, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<String> {
        let pairs = match overrides {
            Some(o) => override_pairs(o)?,
            None => Vec::new(),
        };
        // The text of a scenario that loads but does not build would mislead: validated to the
        // end first.
        Scenario::load(name_or_path)
            .and_then(|s| s.with_overrides(&pairs))
            .and_then(|s| Setup::build(&s))
            .and_then(|_| annotated(name_or_path, &pairs))
            .map_err(scenario_error)
    }

    /// The machine as MJCF text for MuJoCo: both arms with their cylinder triangles lumped onto
    /// the links they pin to at the start posture (as `ArmModel.lumped`), the object a free body
    /// welded to both flanges, the start as the keyframe "start", implicitfast at the control
    /// period. No hydraulics: the joints are unactuated.
    fn to_mjcf(&self) -> PyResult<String> {
        dualarm_sim::setup::plant::mjcf(&self.setup).map_err(scenario_error)
    }

    /// Writes the scenario as an FMI 2.0 co-simulation FMU at `path`: the plant (the exact
    /// environment: valve commands in, sensor readings and the truth out), or with
    /// `controller` ("cmc", "pc", "pc-adaptive") that controller (readings in, valve commands
    /// out); docs/fmi.md lists the variables. Returns the path. The FMU's binary is the one the
    /// package ships (`dualarm.fmu.library()`); a `ValueError` names a controller that is not a
    /// dual-arm one.
    #[pyo3(signature = (path, controller = None))]
    fn to_fmu<'py>(
        &self,
        py: Python<'py>,
        path: Bound<'py, PyAny>,
        controller: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let role = match controller {
            None => Role::Plant,
            Some(name) => Role::Controller(name.to_owned()),
        };
        let scenario = self.inner().clone();
        let scenario_toml = scenario.to_toml();
        let fmu = py
            .detach(|| Fmu::new(role.clone(), scenario))
            .map_err(PyValueError::new_err)?;
        py.import("dualarm.fmu")?.call_method1(
            "write",
            (
                path,
                role.model_identifier(),
                fmu.model_description(),
                role.to_toml(),
                scenario_toml,
            ),
        )
    }

    /// The kinematic and static design check of both arms along the path.
    #[pyo3(signature = (samples = 241))]
    fn design_report<'py>(&self, py: Python<'py>, samples: usize) -> PyResult<Bound<'py, PyDict>> {
        if samples < 2 {
            return Err(PyValueError::new_err("samples: must be at least 2"));
        }
        let r = py
            .detach(|| DesignReport::run(&self.setup, samples))
            .map_err(scenario_error)?;
        let (a, b) = r.clearance.links;
        let clearance = dict!(py, {
            "arms_m" => r.clearance.arms,
            "links" => vector(py, &[a as i64, b as i64]),
            "time_s" => r.clearance.time,
            "object_m" => r.clearance.object,
            "supports_m" => r.clearance.supports,
        });
        Ok(dict!(py, {
            "times" => vector(py, &r.times),
            "min_contact_grasp_moment" => r.min_contact_grasp_moment,
            "left" => arm_report(py, &r.left)?,
            "right" => arm_report(py, &r.right)?,
            "clearance" => clearance,
        }))
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner().spec.meta.name)
    }

    /// Pickles through its merged TOML text, so that a scenario travels to another process
    /// (a process pool, a cluster's worker) and loads there as the same scenario.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = py.get_type::<PyScenario>().getattr("from_toml")?;
        Ok((from_toml, (self.inner().to_toml(),)))
    }
}

/// Dotted keys and their values as TOML, each refused naming its key.
fn override_pairs(overrides: &Bound<'_, PyDict>) -> PyResult<Vec<(String, toml::Value)>> {
    let mut pairs = Vec::with_capacity(overrides.len());
    for (k, v) in overrides.iter() {
        let key: String = k.extract()?;
        let value = convert::to_toml(&v).map_err(|why| scenario_error(format!("{key}: {why}")))?;
        pairs.push((key, value));
    }
    Ok(pairs)
}

/// One arm's part of the design report.
fn arm_report<'py>(py: Python<'py>, r: &ArmReport) -> PyResult<Bound<'py, PyDict>> {
    let actuators = PyList::empty(py);
    for a in &r.actuators {
        let e = if a.cylinder {
            dict!(py, {
                "kind" => "cylinder",
                "bore" => a.size,
                "rod_diameter" => a.rod_diameter,
                "stroke" => a.stroke,
            })
        } else {
            dict!(py, {
                "kind" => "rotary",
                "displacement" => a.size,
                "angular_range" => a.stroke,
            })
        };
        e.set_item("valve_flow_lpm_at_70bar", a.valve_flow_lpm)?;
        e.set_item("natural_frequency_hz", a.natural_frequency_hz)?;
        actuators.append(e)?;
    }
    Ok(dict!(py, {
        "joint_angles" => rows(py, r.joint_angles.iter().map(|q| q.as_slice()))?,
        "min_singular_value" => vector(py, &r.min_singular_value),
        "reach_ratio" => vector(py, &r.reach_ratio),
        "joint_margin" => vector(py, &r.joint_margin),
        "stroke_margin" => vector(py, &r.stroke_margin),
        "demand_half_share" => vector(py, &r.demand_half_share),
        "demand_min_contact" => vector(py, &r.demand_min_contact),
        "capacity_ratio" => vector(py, &r.capacity_ratio),
        "actuators" => actuators,
    }))
}

/// One arm of a scenario (Python class `ArmModel`).
#[pyclass(name = "ArmModel", module = "dualarm._core", frozen)]
pub(crate) struct PyArmModel {
    setup: ArmSetup,
    side: &'static str,
    /// Each link's radius for the clearance checks and the URDF's collision geometry (m).
    radii: [f64; DOF],
}

#[pymethods]
impl PyArmModel {
    /// The arm `arm` ("left" or "right") of a built-in scenario or scenario file.
    #[staticmethod]
    #[pyo3(signature = (name_or_path, arm = "left"))]
    fn load(name_or_path: &str, arm: &str) -> PyResult<Self> {
        Self::build(&Setup::load(name_or_path).map_err(scenario_error)?, arm)
    }

    /// The arm `arm` ("left" or "right") of a loaded scenario.
    #[staticmethod]
    #[pyo3(signature = (scenario, arm = "left"))]
    fn from_scenario(scenario: &PyScenario, arm: &str) -> PyResult<Self> {
        Self::build(&scenario.setup, arm)
    }

    /// "left" (arm 1, {T1}) or "right" (arm 2, {T2}).
    #[getter]
    fn arm(&self) -> &'static str {
        self.side
    }

    /// Lower and upper joint limits (rad), shape (7, 2).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let limits: Vec<[f64; 2]> = self
            .setup
            .model
            .links
            .iter()
            .map(|l| [l.lower, l.upper])
            .collect();
        rows(py, limits.iter().map(|l| l.as_slice()))
    }

    /// The scenario's start posture for inverse kinematics (rad).
    #[getter]
    fn posture<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.setup.posture.as_slice())
    }

    /// Indices (0-based) of the cylinder-driven joints.
    #[getter]
    fn cylinder_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<usize>> {
        let joints: Vec<usize> = self.setup.model.cylinders.iter().map(|c| c.joint).collect();
        vector(py, &joints)
    }

    /// 4 × 4 pose of the flange in the world.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints("q", q)?;
        Ok(matrix(
            py,
            &self.setup.model.flange_pose(&q).to_homogeneous(),
        ))
    }

    /// World poses of all 13 body frames (7 links, then barrel and rod of each cylinder), (13, 4, 4).
    fn body_poses<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let q = joints("q", q)?;
        Ok(poses(py, &self.setup.model.body_poses(&q)))
    }

    /// 6 × 7 flange Jacobian, rows [v; ω] of the flange origin, in `frame` "world" or "flange" axes.
    #[pyo3(signature = (q, frame = "world"))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints("q", q)?;
        let j = match frame {
            "world" => self.setup.model.jacobian_world(&q),
            "flange" => self.setup.model.jacobian_flange(&q),
            _ => {
                return Err(PyValueError::new_err(
                    "frame: must be \"world\" or \"flange\"",
                ));
            }
        };
        Ok(matrix(py, &j))
    }

    /// Joint-space mass matrix, with or without the cylinder bodies.
    #[pyo3(signature = (q, cylinders = true))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        cylinders: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints("q", q)?;
        Ok(matrix(py, &self.setup.model.mass_matrix(&q, cylinders)))
    }

    /// Joint torques M(q) q̈ + h(q, q̇) of the free arm, gravity included.
    #[pyo3(signature = (q, qd, qdd, cylinders = true))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
        cylinders: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (joints("q", q)?, joints("qd", qd)?, joints("qdd", qdd)?);
        let torques = self.setup.model.inverse_dynamics(&q, &qd, &qdd, cylinders);
        Ok(vector(py, torques.as_slice()))
    }

    /// Gravity torques G(q).
    #[pyo3(signature = (q, cylinders = true))]
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        cylinders: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints("q", q)?;
        let torques = self.setup.model.gravity_torques(&q, cylinders);
        Ok(vector(py, torques.as_slice()))
    }

    /// Pin-to-pin length of each cylinder (m).
    fn cylinder_lengths<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints("q", q)?;
        Ok(self.per_cylinder(py, &q, |l, _| l.value))
    }

    /// Rate of each cylinder's length (m/s), dl/dq · q̇.
    fn cylinder_length_rates<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        qd: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (joints("q", q)?, joints("qd", qd)?);
        Ok(self.per_cylinder(py, &q, |l, c| l.d1 * qd[c.joint]))
    }

    /// Cylinder strokes x = l − l_0 (m).
    fn cylinder_strokes<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints("q", q)?;
        Ok(self.per_cylinder(py, &q, |l, c| l.value - c.length_at_zero_stroke))
    }

    /// The model's constant description (base, placements, bodies, pins) as plain numbers.
    fn description<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.setup.model;
        let placements: Vec<Pose> = m.links.iter().map(|l| l.placement).collect();
        let bodies = m.bodies();
        let cylinders = &m.cylinders;
        let masses: Vec<f64> = bodies.iter().map(|b| b.inertia.mass).collect();
        let joints: Vec<usize> = cylinders.iter().map(|c| c.joint).collect();
        let closed: Vec<f64> = cylinders.iter().map(|c| c.length_at_zero_stroke).collect();
        let drives: Vec<&str> = self
            .setup
            .actuators
            .iter()
            .map(|a| match a.drive {
                Drive::Rotary { .. } => "rotary",
                Drive::Cylinder { .. } => "cylinder",
            })
            .collect();
        Ok(dict!(py, {
            "base" => matrix(py, &m.base.to_homogeneous()),
            "flange" => matrix(py, &m.flange.to_homogeneous()),
            "placements" => poses(py, &placements),
            "gravity" => vector(py, m.gravity.as_slice()),
            "masses" => vector(py, &masses),
            "coms" => rows(py, bodies.iter().map(|b| b.inertia.com.as_slice()))?,
            "inertias" => convert::matrices(py, bodies.iter().map(|b| b.inertia.inertia)),
            "cylinder_joints" => vector(py, &joints),
            "barrel_pins" => rows(py, cylinders.iter().map(|c| c.triangle.barrel_pin.as_slice()))?,
            "rod_pins" => rows(py, cylinders.iter().map(|c| c.triangle.rod_pin.as_slice()))?,
            "lengths_at_zero_stroke" => vector(py, &closed),
            "drives" => drives,
        }))
    }

    /// This arm with each cylinder's barrel welded to the link its barrel pin sits on and its
    /// rod to the driven joint's link, where they are at the posture `q` (the model the MJCF
    /// export describes); the cylinders keep their geometry and carry no mass.
    fn lumped(&self, q: Vec<f64>) -> PyResult<Self> {
        let q = joints("q", q)?;
        let mut setup = self.setup.clone();
        setup.model = setup.model.lumped(&q);
        Ok(Self {
            setup,
            side: self.side,
            radii: self.radii,
        })
    }

    /// URDF text of the arm without its cylinder bodies, each link's capsule (`link_radii`) as
    /// its collision cylinder.
    fn to_urdf(&self) -> String {
        self.setup
            .model
            .to_urdf(&format!("dualarm_{}", self.side), Some(&self.radii))
    }

    /// Each link's radius as a capsule along its segment (m): the scenario's `arm.link_radii`.
    #[getter]
    fn link_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.radii)
    }

    fn __repr__(&self) -> String {
        format!(
            "ArmModel(arm={:?}, joints=7, cylinders at J{:?})",
            self.side,
            self.setup
                .model
                .cylinders
                .iter()
                .map(|c| c.joint + 1)
                .collect::<Vec<_>>()
        )
    }
}

impl PyArmModel {
    /// `f` of each cylinder's length (value and derivatives at `q`) and its description.
    fn per_cylinder<'py>(
        &self,
        py: Python<'py>,
        q: &JointVector,
        f: impl Fn(&Coordinate, &Cylinder) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let m = &self.setup.model;
        let values: Vec<f64> = m
            .cylinder_lengths(q)
            .iter()
            .zip(&m.cylinders)
            .map(|(l, c)| f(l, c))
            .collect();
        vector(py, &values)
    }

    fn build(scenario: &Setup, arm: &str) -> PyResult<Self> {
        let [left, right] = &scenario.plant().arms;
        let radii = scenario.link_radii();
        match arm {
            "left" => Ok(Self {
                setup: left.clone(),
                side: "left",
                radii,
            }),
            "right" => Ok(Self {
                setup: right.clone(),
                side: "right",
                radii,
            }),
            _ => Err(PyValueError::new_err("arm: must be \"left\" or \"right\"")),
        }
    }
}
