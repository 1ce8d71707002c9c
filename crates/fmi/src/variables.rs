//! The FMUs' variables, declared once: each group of ports is a visit ([`Ports`]) that names a
//! value and hands it over, so that the model description's list, the value references and the
//! values read or written at run time come from the same function.
//!
//! Names follow the snapshot's scheme ([`dualarm_sim::snapshot`]: arms and joints from 1) in
//! FMI 2.0's structured convention (§2.2.9: identifiers joined by dots), axes as the last
//! identifier (`arm1.wrist.Fx`, `object.position.x`).

use dualarm_model::bits::{BitsVisitor, visit_f64};
use dualarm_model::machine::Drive;
use dualarm_model::{DOF, Measurements};
use dualarm_sim::setup::Setup;

/// What a variable is to the importer (FMI 2.0 §2.2.7, `causality`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before each step (valve commands, or a controller's readings).
    Input,
    /// Computed by the FMU.
    Output,
    /// Fixed before the initialisation ends (`variability="fixed"`).
    Parameter,
}

/// One variable of a model description.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The structured name.
    pub name: String,
    /// Input, output or parameter.
    pub causality: Causality,
    /// Its unit, one of [`UNITS`] ("1" for dimensionless).
    pub unit: &'static str,
    /// One line of meaning.
    pub description: String,
    /// Its value when the FMU is instantiated (the start value of inputs and parameters).
    pub start: f64,
    /// The interval it is clipped to, if any.
    pub range: Option<(f64, f64)>,
}

/// What a visit declares of a port besides its value.
pub struct Port {
    /// The structured name.
    pub name: String,
    /// Its unit, one of [`UNITS`].
    pub unit: &'static str,
    /// One line of meaning.
    pub description: String,
}

/// Sees the ports of a group in a fixed order; `declare` builds the declaration only when asked
/// (reading values names nothing).
pub trait Ports {
    /// One real port.
    fn port(&mut self, declare: &dyn Fn() -> Port, value: &mut f64);
}

/// A group of ports: called with the [`Ports`] that should see them.
pub type Group<'a> = dyn FnMut(&mut dyn Ports) + 'a;

/// What sees an FMU's groups of ports in value-reference order, each with its causality.
pub type GroupVisitor<'a> = dyn FnMut(Causality, &mut Group<'_>) + 'a;

/// The units the variables use, with their SI base-unit exponents (kg, m, s, rad) for the
/// model description's `UnitDefinitions` (FMI 2.0 §2.2.2).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("kg", [1, 0, 0, 0]),
    ("Pa", [1, -1, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
];

/// The axes of a wrench's six entries, [f; m].
pub const WRENCH_AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];

/// Visits six wrench entries as `{prefix}.Fx` … `{prefix}.Mz` (N, then N.m).
pub fn visit_wrench(p: &mut dyn Ports, prefix: &str, what: &str, w: &mut [f64]) {
    for (k, (axis, x)) in WRENCH_AXES.iter().zip(w.iter_mut()).enumerate() {
        p.port(
            &|| Port {
                name: format!("{prefix}.{axis}"),
                unit: if k < 3 { "N" } else { "N.m" },
                description: format!("{what}, {}", if k < 3 { "force" } else { "moment" }),
            },
            x,
        );
    }
}

/// Visits entries as `{prefix}.{axis}` for the given axis names, all in `unit`.
pub fn visit_axes(
    p: &mut dyn Ports,
    prefix: &str,
    axes: &[&str],
    unit: &'static str,
    what: &str,
    values: &mut [f64],
) {
    for (axis, x) in axes.iter().zip(values.iter_mut()) {
        p.port(
            &|| Port {
                name: format!("{prefix}.{axis}"),
                unit,
                description: what.to_string(),
            },
            x,
        );
    }
}

/// The unit of each joint's stroke: m for a cylinder, rad for a vane (arm by arm).
pub fn stroke_units(setup: &Setup) -> [[&'static str; DOF]; 2] {
    let arms = &setup.plant().arms;
    [0, 1].map(|i| {
        arms[i].actuators.map(|a| match a.drive {
            Drive::Cylinder { .. } => "m",
            Drive::Rotary { .. } => "rad",
        })
    })
}

/// Visits one number per arm and joint as `arm{i}.J{j}.{field}` (dimensionless), described by
/// `what(i, j)` (arms and joints from 1).
fn visit_joints(
    p: &mut dyn Ports,
    field: &str,
    what: &dyn Fn(usize, usize) -> String,
    values: &mut [[f64; DOF]; 2],
) {
    for (i, arm) in values.iter_mut().enumerate() {
        for (j, x) in arm.iter_mut().enumerate() {
            let (i, j) = (i + 1, j + 1);
            p.port(
                &|| Port {
                    name: format!("arm{i}.J{j}.{field}"),
                    unit: "1",
                    description: what(i, j),
                },
                x,
            );
        }
    }
}

/// Visits the valve commands as `arm{i}.J{j}.valve` (normalised spool openings in [−1, 1]).
pub fn visit_valves(p: &mut dyn Ports, commands: &mut [[f64; DOF]; 2]) {
    let what = |i, j| {
        format!(
            "Valve command of arm {i}'s joint {j}: normalised spool opening in [-1, 1] (clipped), \
             held over each control period"
        )
    };
    visit_joints(p, "valve", &what, commands);
}

/// Visits the sensor monitor's wrist flags as `arm{i}.wrist.sensor_flag` (the closed loop's
/// `wrist_flags` channel).
pub fn visit_wrist_flags(p: &mut dyn Ports, flags: &mut [f64; 2]) {
    for (i, x) in flags.iter_mut().enumerate() {
        let i = i + 1;
        p.port(
            &|| Port {
                name: format!("arm{i}.wrist.sensor_flag"),
                unit: "1",
                description: format!(
                    "Arm {i}'s wrist sensor: the sensor monitor's flag of the step's reading: 0 \
                     read (or the scenario's monitor.enabled false), 1 dead and replaced by the \
                     one the other wrist implies with the last net wrench"
                ),
            },
            x,
        );
    }
}

/// Visits the sensor monitor's flags as `arm{i}.J{j}.sensor_flag` (the closed loop's
/// `sensor_flags` channel, joint by joint).
pub fn visit_sensor_flags(p: &mut dyn Ports, flags: &mut [[f64; DOF]; 2]) {
    let what = |i, j| {
        format!(
            "Arm {i}, joint {j}: the sensor monitor's flag of the step's readings: 0 consistent \
             (or the scenario's monitor.enabled false), 1 encoder replaced by the angle its \
             stroke implies, 2 stroke replaced by the one its encoder implies, 3 (4) chamber A's \
             (B's) pressure replaced by the one the required force implies, 5 valve passing less \
             than its model and its flow coefficients rescaled"
        )
    };
    visit_joints(p, "sensor_flag", &what, flags);
}

/// Visits what the sensors read, arm by arm: each joint's `angle` (rad), `stroke` (m for a
/// cylinder, rad for a vane), `p_a`, `p_b` (Pa), then the wrist's wrench `wrist.Fx` … `Mz`; last
/// the machine's supply pressure reading `supply.pressure` (Pa).
pub fn visit_readings(p: &mut dyn Ports, units: &[[&'static str; DOF]; 2], m: &mut Measurements) {
    for (i, arm_units) in units.iter().enumerate() {
        let n = i + 1;
        for (j, &stroke) in arm_units.iter().enumerate() {
            let k = j + 1;
            let [pa, pb] = &mut m.pressures[i][j];
            let entries: [(&str, &'static str, String, &mut f64); 4] = [
                (
                    "angle",
                    "rad",
                    "encoder reading of the joint angle".into(),
                    &mut m.q[i][j],
                ),
                (
                    "stroke",
                    stroke,
                    if stroke == "m" {
                        "cylinder stroke reading".into()
                    } else {
                        "vane angle reading".into()
                    },
                    &mut m.strokes[i][j],
                ),
                ("p_a", "Pa", "chamber A pressure reading".into(), pa),
                ("p_b", "Pa", "chamber B pressure reading".into(), pb),
            ];
            for (field, unit, what, x) in entries {
                p.port(
                    &|| Port {
                        name: format!("arm{n}.J{k}.{field}"),
                        unit,
                        description: format!("Arm {n}, joint {k}: {what}"),
                    },
                    x,
                );
            }
        }
        visit_wrench(
            p,
            &format!("arm{n}.wrist"),
            &format!(
                "Arm {n}'s wrist sensor reading of the wrench it applies to the object, in its \
                 grasp frame {{T{n}}}"
            ),
            m.wrist[i].as_mut_slice(),
        );
    }
    p.port(
        &|| Port {
            name: "supply.pressure".into(),
            unit: "Pa",
            description: "Supply pressure transducer reading p_S (absolute), both arms' one supply"
                .into(),
        },
        &mut m.supply,
    );
}

/// Collects the declarations of a visit, with the values it saw as start values.
pub struct Declarations<'a> {
    /// Where they go.
    pub out: &'a mut Vec<Variable>,
    /// The causality of this group.
    pub causality: Causality,
    /// The range of this group's values, if clipped.
    pub range: Option<(f64, f64)>,
}

impl Ports for Declarations<'_> {
    fn port(&mut self, declare: &dyn Fn() -> Port, value: &mut f64) {
        let p = declare();
        self.out.push(Variable {
            name: p.name,
            causality: self.causality,
            unit: p.unit,
            description: p.description,
            start: *value,
            range: self.range,
        });
    }
}

/// Reads a visit's values in order.
pub struct Values<'a>(pub &'a mut Vec<f64>);

impl Ports for Values<'_> {
    fn port(&mut self, _declare: &dyn Fn() -> Port, value: &mut f64) {
        self.0.push(*value);
    }
}

/// Writes values at given positions of a visit (counted over all its groups), the other ports
/// untouched.
pub struct Writes<'a> {
    /// (position, new value) pairs.
    pub values: &'a [(usize, f64)],
    /// Ports seen so far.
    pub seen: usize,
}

impl Ports for Writes<'_> {
    fn port(&mut self, _declare: &dyn Fn() -> Port, value: &mut f64) {
        for &(at, x) in self.values {
            if at == self.seen {
                *value = x;
            }
        }
        self.seen += 1;
    }
}

/// A visit's values as exact bits ([`dualarm_model::bits`]), named `{prefix}.{name}`.
pub struct BitsPorts<'a> {
    prefix: &'a str,
    inner: &'a mut dyn BitsVisitor,
}

impl<'a> BitsPorts<'a> {
    /// The ports' values as words of `inner`, their names after `prefix`.
    pub fn new(prefix: &'a str, inner: &'a mut dyn BitsVisitor) -> Self {
        Self { prefix, inner }
    }
}

impl Ports for BitsPorts<'_> {
    fn port(&mut self, declare: &dyn Fn() -> Port, value: &mut f64) {
        let prefix = self.prefix;
        visit_f64(
            self.inner,
            &|| format!("{prefix}.{}", declare().name),
            value,
        );
    }
}
