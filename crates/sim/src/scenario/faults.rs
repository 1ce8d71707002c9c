//! A scenario's `[[faults]]`: the kinds a fault can be, what each needs, and the checked entries
//! the environment's fault wrapper (`crate::faults`) applies.
//!
//! Each fault has a `kind`, a `start` (s) and a `duration` (s); most also name an `arm` (1 or 2)
//! and a `joint` (1 to 7), and a `size` in the units of its kind:
//!
//! | kind | what happens in [start, start + duration) | size |
//! |---|---|---|
//! | `encoder_noise`, `stroke_noise`, `pressure_noise`, `wrist_noise` | extra white noise on that sensor of one arm (both without `arm`) | standard deviation (rad, m or rad, Pa, N and N·m) |
//! | `encoder_bias`, `pressure_bias` | a step on one joint's reading (both chambers for pressure) | rad, Pa |
//! | `wrist_bias` | a step on one wrist's force along `axis` ("x", "y" or "z" of {Ti}, default z) | N |
//! | `encoder_freeze`, `stroke_freeze` | one joint's reading held at its value at `start` | — |
//! | `pressure_freeze` | one joint's chamber A pressure transducer held at its value at `start` | — |
//! | `wrist_dropout` | one wrist sensor reads zero | — |
//! | `valve_flow_drop` | one valve's flow coefficients × `size` | factor |
//! | `valve_stuck` | one valve held at its last command before `start` | — |
//! | `supply_drop` | the supply pressure ramps to `size` over `duration` and stays there | Pa |
//! | `mass_added` | `size` more mass at the object's centre of mass from `start` on (`duration` unused) | kg |

use crate::ScenarioError;
use dualarm_model::DOF;
use serde::Deserialize;

/// One `[[faults]]` entry as the scenario writes it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// What goes wrong ([`FaultKind`], by its name in [`KINDS`]).
    pub kind: String,
    /// When it starts (s).
    pub start: f64,
    /// How long it lasts (s).
    pub duration: f64,
    /// The arm: 1 (left) or 2 (right).
    #[serde(default)]
    pub arm: Option<usize>,
    /// The joint, 1 to 7.
    #[serde(default)]
    pub joint: Option<usize>,
    /// Its size, in the units of its kind.
    #[serde(default)]
    pub size: Option<f64>,
    /// The wrist force's axis a `wrist_bias` steps ("x", "y" or "z" of {Ti}; z by default).
    #[serde(default)]
    pub axis: Option<String>,
}

/// What goes wrong (the module's table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)] // Each variant is its row of the module's table.
pub enum FaultKind {
    EncoderNoise,
    StrokeNoise,
    PressureNoise,
    WristNoise,
    EncoderBias,
    PressureBias,
    WristBias,
    EncoderFreeze,
    StrokeFreeze,
    PressureFreeze,
    WristDropout,
    ValveFlowDrop,
    ValveStuck,
    SupplyDrop,
    MassAdded,
}

/// Which sizes a kind takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SizeRule {
    /// None: the kind has no size.
    Unused,
    /// Any finite number (a bias).
    Finite,
    /// Finite and ≥ 0 (a standard deviation, a factor, a pressure, a mass).
    NonNegative,
}

/// A kind's name and what an entry of it must give.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindProperties {
    /// The kind.
    pub kind: FaultKind,
    /// Its name in a scenario file.
    pub name: &'static str,
    /// Whether the entry must name its arm (the others touch both arms without one).
    pub needs_arm: bool,
    /// Whether the entry must name its joint.
    pub needs_joint: bool,
    /// Which sizes it takes.
    pub size: SizeRule,
    /// Whether it lasts from `start` to the run's end, its `duration` unused.
    pub permanent: bool,
}

const fn kind(
    kind: FaultKind,
    name: &'static str,
    needs_arm: bool,
    needs_joint: bool,
    size: SizeRule,
) -> KindProperties {
    KindProperties {
        kind,
        name,
        needs_arm,
        needs_joint,
        size,
        permanent: false,
    }
}

/// Every kind, in the module table's order.
pub const KINDS: &[KindProperties] = {
    use FaultKind::*;
    use SizeRule::*;
    &[
        kind(EncoderNoise, "encoder_noise", false, false, NonNegative),
        kind(StrokeNoise, "stroke_noise", false, false, NonNegative),
        kind(PressureNoise, "pressure_noise", false, false, NonNegative),
        kind(WristNoise, "wrist_noise", false, false, NonNegative),
        kind(EncoderBias, "encoder_bias", true, true, Finite),
        kind(PressureBias, "pressure_bias", true, true, Finite),
        kind(WristBias, "wrist_bias", true, false, Finite),
        kind(EncoderFreeze, "encoder_freeze", true, true, Unused),
        kind(StrokeFreeze, "stroke_freeze", true, true, Unused),
        kind(PressureFreeze, "pressure_freeze", true, true, Unused),
        kind(WristDropout, "wrist_dropout", true, false, Unused),
        kind(ValveFlowDrop, "valve_flow_drop", true, true, NonNegative),
        kind(ValveStuck, "valve_stuck", true, true, Unused),
        kind(SupplyDrop, "supply_drop", false, false, NonNegative),
        KindProperties {
            permanent: true,
            ..kind(MassAdded, "mass_added", false, false, NonNegative)
        },
    ]
};

impl FaultKind {
    /// Its properties: its row of [`KINDS`].
    pub fn properties(self) -> &'static KindProperties {
        // Every variant has its row (a test checks the table's order).
        &KINDS[self as usize]
    }

    /// Its name in a scenario file.
    pub fn name(self) -> &'static str {
        self.properties().name
    }
}

/// A checked fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    /// What goes wrong.
    pub kind: FaultKind,
    /// When it starts (s).
    pub start: f64,
    /// When it ends (s; infinite for a permanent kind).
    pub end: f64,
    /// The arms it touches (0-based).
    pub arms: [bool; 2],
    /// 0-based joint.
    pub joint: usize,
    /// Its size, in the units of its kind (0 for a kind without one).
    pub size: f64,
    /// The wrist force's component a `wrist_bias` steps (0, 1, 2: x, y, z of {Ti}).
    pub axis: usize,
}

impl Fault {
    /// Whether it acts at `t`.
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && t < self.end
    }

    /// The first arm it touches (0-based): the one a single-arm kind acts on.
    pub fn arm(&self) -> usize {
        if self.arms[0] { 0 } else { 1 }
    }
}

/// Checks a scenario's faults, naming `faults[i].field` at fault.
pub fn check(specs: &[FaultSpec]) -> Result<Vec<Fault>, ScenarioError> {
    specs
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let key = |field: &str| format!("faults[{i}].{field}");
            let props = KINDS.iter().find(|k| k.name == f.kind).ok_or_else(|| {
                let known: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
                ScenarioError::new(
                    key("kind"),
                    format!("unknown fault {:?} (known: {})", f.kind, known.join(", ")),
                )
            })?;
            if !(f.start.is_finite() && f.start >= 0.0) {
                return Err(ScenarioError::new(key("start"), "must be finite and >= 0"));
            }
            if !(f.duration.is_finite() && f.duration > 0.0) {
                return Err(ScenarioError::new(
                    key("duration"),
                    "must be finite and > 0",
                ));
            }
            let arms = match f.arm {
                Some(a @ 1..=2) => [a == 1, a == 2],
                Some(_) => return Err(ScenarioError::new(key("arm"), "must be 1 or 2")),
                None if props.needs_arm => {
                    return Err(ScenarioError::new(key("arm"), "is required by this kind"));
                }
                None => [true, true],
            };
            let joint = match f.joint {
                Some(j @ 1..=DOF) => j - 1,
                Some(_) => return Err(ScenarioError::new(key("joint"), "must be 1 to 7")),
                None if props.needs_joint => {
                    return Err(ScenarioError::new(key("joint"), "is required by this kind"));
                }
                None => 0,
            };
            let size = match f.size {
                Some(s) if s.is_finite() => s,
                Some(_) => return Err(ScenarioError::new(key("size"), "must be finite")),
                None if props.size != SizeRule::Unused => {
                    return Err(ScenarioError::new(key("size"), "is required by this kind"));
                }
                None => 0.0,
            };
            if props.size == SizeRule::NonNegative && size < 0.0 {
                return Err(ScenarioError::new(
                    key("size"),
                    "must be >= 0 for this kind",
                ));
            }
            let axis = match (f.axis.as_deref(), props.kind) {
                (None, _) => 2,
                (Some(a), FaultKind::WristBias) => ["x", "y", "z"]
                    .iter()
                    .position(|x| *x == a)
                    .ok_or_else(|| {
                        ScenarioError::new(
                            key("axis"),
                            format!("must be \"x\", \"y\" or \"z\", got {a:?}"),
                        )
                    })?,
                (Some(_), _) => {
                    return Err(ScenarioError::new(
                        key("axis"),
                        "is taken by wrist_bias only",
                    ));
                }
            };
            let end = if props.permanent {
                f64::INFINITY
            } else {
                f.start + f.duration
            };
            Ok(Fault {
                kind: props.kind,
                start: f.start,
                end,
                arms,
                joint,
                size,
                axis,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_its_row_of_the_table() {
        for (i, k) in KINDS.iter().enumerate() {
            assert_eq!(k.kind as usize, i, "{}", k.name);
            assert_eq!(k.kind.name(), k.name);
        }
        assert_eq!(KINDS.len(), FaultKind::MassAdded as usize + 1);
    }

    #[test]
    fn the_key_table_lists_every_kind() {
        let key = super::super::keys::KEYS
            .iter()
            .find(|k| k.path == "faults[i].kind")
            .expect("declared");
        let listed = key
            .meaning
            .split_once(": ")
            .and_then(|(_, rest)| rest.split_once(" ("))
            .map(|(names, _)| names.split(", ").collect::<Vec<_>>())
            .expect("a list of names");
        assert_eq!(listed, KINDS.iter().map(|k| k.name).collect::<Vec<_>>());
    }

    fn spec(kind: &str, axis: Option<&str>) -> FaultSpec {
        FaultSpec {
            kind: kind.into(),
            start: 1.0,
            duration: 1.0,
            arm: Some(1),
            joint: Some(2),
            size: Some(50.0),
            axis: axis.map(Into::into),
        }
    }

    #[test]
    fn a_wrist_bias_takes_an_axis_and_no_other_kind_does() {
        let axis = |a| check(&[spec("wrist_bias", a)]).map(|f| f[0].axis);
        assert_eq!(axis(None), Ok(2));
        assert_eq!(axis(Some("x")), Ok(0));
        assert_eq!(axis(Some("y")), Ok(1));
        let e = axis(Some("up")).unwrap_err();
        assert_eq!(e.key, "faults[0].axis");
        assert!(e.message.contains("\"x\""), "{e}");
        let e = check(&[spec("encoder_bias", Some("x"))]).unwrap_err();
        assert_eq!(e.key, "faults[0].axis");
    }
}
