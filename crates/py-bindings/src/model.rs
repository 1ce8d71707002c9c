//! Bindings of scenarios and arm models (`dualarm.Scenario`, `dualarm.ArmModel`).

use crate::scenario_error;
use dualarm_model::arm_model::{BODIES, CYLINDERS, Cylinder};
use dualarm_model::body_tree::Coordinate;
use dualarm_model::machine::{ArmSetup, Drive};
use dualarm_model::{DOF, JointVector, Pose};
use dualarm_sim::design_report::{ArmReport, DesignReport};
use dualarm_sim::scenario::show::annotated;
use dualarm_sim::setup::Setup;
use dualarm_sim::{Scenario, ScenarioError};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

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

    /// The kinematic and static design check of both arms along the path.
    #[pyo3(signature = (samples = 241))]
    fn design_report<'py>(&self, py: Python<'py>, samples: usize) -> PyResult<Bound<'py, PyDict>> {
        if samples < 2 {
            return Err(PyValueError::new_err("samples: must be at least 2"));
        }
        let r = py
            .detach(|| DesignReport::run(&self.setup, samples))
            .map_err(scenario_error)?;
        let out = PyDict::new(py);
        out.set_item("times", r.times.clone().into_pyarray(py))?;
        out.set_item("min_contact_grasp_moment", r.min_contact_grasp_moment)?;
        out.set_item("left", arm_report(py, &r.left)?)?;
        out.set_item("right", arm_report(py, &r.right)?)?;
        let c = PyDict::new(py);
        c.set_item("arms_m", r.clearance.arms)?;
        let (a, b) = r.clearance.links;
        c.set_item("links", vec![a as i64, b as i64].into_pyarray(py))?;
        c.set_item("time_s", r.clearance.time)?;
        c.set_item("object_m", r.clearance.object)?;
        c.set_item("supports_m", r.clearance.supports)?;
        out.set_item("clearance", c)?;
        Ok(out)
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
        let value = to_toml(&v).map_err(|why| scenario_error(format!("{key}: {why}")))?;
        pairs.push((key, value));
    }
    Ok(pairs)
}

fn arm_report<'py>(py: Python<'py>, r: &ArmReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = r.joint_angles.len();
    let q = Array2::from_shape_fn((n, DOF), |(i, j)| r.joint_angles[i][j]);
    d.set_item("joint_angles", q.into_pyarray(py))?;
    d.set_item(
        "min_singular_value",
        r.min_singular_value.clone().into_pyarray(py),
    )?;
    d.set_item("reach_ratio", r.reach_ratio.clone().into_pyarray(py))?;
    for (name, v) in [
        ("joint_margin", &r.joint_margin),
        ("stroke_margin", &r.stroke_margin),
        ("demand_half_share", &r.demand_half_share),
        ("demand_min_contact", &r.demand_min_contact),
        ("capacity_ratio", &r.capacity_ratio),
    ] {
        d.set_item(name, v.to_vec().into_pyarray(py))?;
    }
    let actuators = pyo3::types::PyList::empty(py);
    for a in &r.actuators {
        let e = PyDict::new(py);
        e.set_item("kind", if a.cylinder { "cylinder" } else { "rotary" })?;
        e.set_item(if a.cylinder { "bore" } else { "displacement" }, a.size)?;
        if a.cylinder {
            e.set_item("rod_diameter", a.rod_diameter)?;
        }
        e.set_item(
            if a.cylinder {
                "stroke"
            } else {
                "angular_range"
            },
            a.stroke,
        )?;
        e.set_item("valve_flow_lpm_at_70bar", a.valve_flow_lpm)?;
        e.set_item("natural_frequency_hz", a.natural_frequency_hz)?;
        actuators.append(e)?;
    }
    d.set_item("actuators", actuators)?;
    Ok(d)
}

/// One arm of a scenario (Python class `ArmModel`).
#[pyclass(name = "ArmModel", module = "dualarm._core", frozen)]
pub(crate) struct PyArmModel {
    setup: ArmSetup,
    side: &'static str,
    /// Each link's radius for the clearance checks and the URDF's collision geometry (m).
    radii: [f64; DOF],
}

fn joints(name: &str, v: Vec<f64>) -> PyResult<JointVector> {
    if v.len() != DOF || v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: needs {DOF} finite values, got {}",
            v.len()
        )));
    }
    Ok(JointVector::from_vec(v))
}

fn matrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn vector<'py>(py: Python<'py>, v: &JointVector) -> Bound<'py, PyArray1<f64>> {
    Array1::from_iter(v.iter().copied()).into_pyarray(py)
}

fn poses<'py>(py: Python<'py>, p: &[Pose]) -> Bound<'py, PyArray3<f64>> {
    let h: Vec<_> = p.iter().map(Pose::to_homogeneous).collect();
    Array3::from_shape_fn((p.len(), 4, 4), |(b, i, j)| h[b][(i, j)]).into_pyarray(py)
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
    fn limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = &self.setup.model.links;
        Array2::from_shape_fn(
            (DOF, 2),
            |(j, k)| if k == 0 { l[j].lower } else { l[j].upper },
        )
        .into_pyarray(py)
    }

    /// The scenario's start posture for inverse kinematics (rad).
    #[getter]
    fn posture<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.setup.posture)
    }

    /// Indices (0-based) of the cylinder-driven joints.
    #[getter]
    fn cylinder_joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<usize>> {
        let joints: Vec<usize> = self.setup.model.cylinders.iter().map(|c| c.joint).collect();
        joints.into_pyarray(py)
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
        Ok(vector(
            py,
            &self.setup.model.inverse_dynamics(&q, &qd, &qdd, cylinders),
        ))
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
        Ok(vector(py, &self.setup.model.gravity_torques(&q, cylinders)))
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
        let d = PyDict::new(py);
        d.set_item("base", matrix(py, &m.base.to_homogeneous()))?;
        d.set_item("flange", matrix(py, &m.flange.to_homogeneous()))?;
        let placements: Vec<Pose> = m.links.iter().map(|l| l.placement).collect();
        d.set_item("placements", poses(py, &placements))?;
        d.set_item("gravity", m.gravity.as_slice().to_vec().into_pyarray(py))?;
        let bodies = m.bodies();
        d.set_item(
            "masses",
            bodies
                .iter()
                .map(|b| b.inertia.mass)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "coms",
            Array2::from_shape_fn((BODIES, 3), |(b, i)| bodies[b].inertia.com[i]).into_pyarray(py),
        )?;
        d.set_item(
            "inertias",
            Array3::from_shape_fn((BODIES, 3, 3), |(b, i, j)| {
                bodies[b].inertia.inertia[(i, j)]
            })
            .into_pyarray(py),
        )?;
        let cyl = &m.cylinders;
        d.set_item(
            "cylinder_joints",
            cyl.iter()
                .map(|c| c.joint)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        d.set_item(
            "barrel_pins",
            Array2::from_shape_fn((CYLINDERS, 3), |(c, i)| cyl[c].triangle.barrel_pin[i])
                .into_pyarray(py),
        )?;
        d.set_item(
            "rod_pins",
            Array2::from_shape_fn((CYLINDERS, 3), |(c, i)| cyl[c].triangle.rod_pin[i])
                .into_pyarray(py),
        )?;
        d.set_item(
            "lengths_at_zero_stroke",
            cyl.iter()
                .map(|c| c.length_at_zero_stroke)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        let drives: Vec<&str> = self
            .setup
            .actuators
            .iter()
            .map(|a| match a.drive {
                Drive::Rotary { .. } => "rotary",
                Drive::Cylinder { .. } => "cylinder",
            })
            .collect();
        d.set_item("drives", drives)?;
        Ok(d)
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
        self.radii.to_vec().into_pyarray(py)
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
        m.cylinder_lengths(q)
            .iter()
            .zip(&m.cylinders)
            .map(|(l, c)| f(l, c))
            .collect::<Vec<_>>()
            .into_pyarray(py)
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

/// How deep a Python value may nest lists and dicts (a scenario needs four levels).
const MAX_DEPTH: usize = 64;

/// A Python value as a TOML value: bool, int, float, str, and lists or dicts of them, nested at
/// most [`MAX_DEPTH`] deep (which also stops a list or dict that contains itself).
fn to_toml(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    to_toml_at(v, 0)
}

fn to_toml_at(v: &Bound<'_, PyAny>, depth: usize) -> Result<toml::Value, String> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
    if depth > MAX_DEPTH {
        return Err(format!(
            "nests lists or dicts deeper than {MAX_DEPTH} levels (one that contains itself?)"
        ));
    }
    let text = |e: PyErr| e.to_string();
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract::<bool>().map_err(text)?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract::<i64>().map_err(text)?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract::<f64>().map_err(text)?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract::<String>().map_err(text)?));
    }
    if !v.is_instance_of::<PyList>() && v.hasattr("tolist").map_err(text)? {
        // numpy scalars and arrays: their Python equivalents (int, float, bool, nested lists).
        return to_toml_at(&v.call_method0("tolist").map_err(text)?, depth);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.extract().map_err(text)?;
        return items
            .iter()
            .map(|x| to_toml_at(x, depth + 1))
            .collect::<Result<_, _>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(
                k.extract::<String>().map_err(text)?,
                to_toml_at(&x, depth + 1)?,
            );
        }
        return Ok(toml::Value::Table(t));
    }
    Err(format!(
        "cannot be set from a {}",
        v.get_type().name().map_err(|e| e.to_string())?
    ))
}
