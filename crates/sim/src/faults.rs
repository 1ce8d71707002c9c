//! Faults of a scenario's `[[faults]]` ([`crate::scenario::faults`]: the kinds and their checks),
//! applied by a wrapper around any [`Environment`]: through its measurements and its named
//! parameters only, so that every engine gets them and the controller is never told.

use crate::ScenarioError;
use crate::scenario::faults::{Fault, FaultKind};
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_f64s, visit_flag, visit_option};
use dualarm_model::{DOF, Measurements, RigidBody, ValveCommands};
use dualarm_plant::environment::{Environment, Parameter, Truth};
use dualarm_plant::error::PlantError;
use dualarm_plant::state::PlantState;

/// A deterministic standard normal number for (`seed`, `tick`, `channel`): SplitMix64 and the
/// Box–Muller transform, so that a reading can be corrupted without state.
fn gaussian(seed: u64, tick: u64, channel: u64) -> f64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let a = mix(seed ^ mix(tick.wrapping_mul(0x1000_0000_01B3) ^ channel));
    let b = mix(a);
    let u1 = ((a >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = (b >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// An environment with faults: the wrapped one's physics, its sensors and parameters changed in
/// each fault's window. A clone copies the faults' memory too (held readings, stuck valves,
/// which parameters are applied): a run's snapshot holds one.
#[derive(Clone)]
pub struct Faulty<E> {
    inner: E,
    faults: Vec<Fault>,
    seed: u64,
    /// The supply pressure and the object the environment was built with.
    supply: f64,
    object: RigidBody,
    /// Readings held by a freeze, taken at its start: (encoder, stroke), or a pressure freeze's
    /// (p_a, p_b), per fault.
    held: Vec<Option<(f64, f64)>>,
    /// The commands of the last tick, for a stuck valve.
    last: ValveCommands,
    stuck: Vec<Option<f64>>,
    /// Which parameter faults have been applied, and restored.
    applied: Vec<bool>,
}

impl<E: Environment> Faulty<E> {
    /// `inner` with `faults`; `supply` and `object` are what it was built with, `seed` the
    /// scenario's.
    /// The faults that start at time 0 apply at once.
    pub fn new(
        inner: E,
        faults: Vec<Fault>,
        seed: u64,
        supply: f64,
        object: RigidBody,
    ) -> Result<Self, PlantError> {
        let n = faults.len();
        let mut faulty = Self {
            inner,
            faults,
            seed,
            supply,
            object,
            held: vec![None; n],
            last: [[0.0; DOF]; 2],
            stuck: vec![None; n],
            applied: vec![false; n],
        };
        faulty.parameters()?;
        Ok(faulty)
    }

    fn tick(&self) -> u64 {
        (self.inner.time() / self.inner.control_period()).round() as u64
    }

    /// Applies, updates and restores the parameter faults at the current time.
    fn parameters(&mut self) -> Result<(), PlantError> {
        let t = self.inner.time();
        for (i, f) in self.faults.iter().enumerate() {
            let arm = f.arm();
            match f.kind {
                FaultKind::ValveFlowDrop if f.active(t) && !self.applied[i] => {
                    self.inner.set_parameter(Parameter::ValveFlowGain {
                        arm,
                        joint: f.joint,
                        factor: f.size,
                    })?;
                    self.applied[i] = true;
                }
                FaultKind::ValveFlowDrop if !f.active(t) && self.applied[i] => {
                    self.inner.set_parameter(Parameter::ValveFlowGain {
                        arm,
                        joint: f.joint,
                        factor: 1.0,
                    })?;
                    self.applied[i] = false;
                }
                // Ramped every tick until it reaches its end value, which then stays.
                FaultKind::SupplyDrop if t >= f.start && !self.applied[i] => {
                    let s = ((t - f.start) / (f.end - f.start)).min(1.0);
                    let p = self.supply + (f.size - self.supply) * s;
                    self.inner.set_parameter(Parameter::SupplyPressure(p))?;
                    self.applied[i] = s >= 1.0;
                }
                FaultKind::MassAdded if t >= f.start && !self.applied[i] => {
                    let mut body = self.object;
                    body.mass += f.size;
                    self.inner.set_parameter(Parameter::Object(body))?;
                    self.applied[i] = true;
                }
                _ => {}
            }
        }
        Ok(())
    }
}

impl<E: Environment + Clone + 'static> Environment for Faulty<E> {
    fn time(&self) -> f64 {
        self.inner.time()
    }

    fn control_period(&self) -> f64 {
        self.inner.control_period()
    }

    fn measurements(&self) -> Measurements {
        let mut m = self.inner.measurements();
        let t = self.inner.time();
        let tick = self.tick();
        for (i, f) in self.faults.iter().enumerate() {
            if !f.active(t) {
                continue;
            }
            let noise = |channel: u64| f.size * gaussian(self.seed ^ i as u64, tick, channel);
            for arm in (0..2).filter(|&a| f.arms[a]) {
                let c = 1000 * arm as u64;
                let j = f.joint;
                match f.kind {
                    FaultKind::EncoderNoise => {
                        (0..DOF).for_each(|k| m.q[arm][k] += noise(c + k as u64))
                    }
                    FaultKind::StrokeNoise => {
                        (0..DOF).for_each(|k| m.strokes[arm][k] += noise(c + 10 + k as u64))
                    }
                    FaultKind::PressureNoise => (0..DOF).for_each(|k| {
                        m.pressures[arm][k][0] += noise(c + 20 + 2 * k as u64);
                        m.pressures[arm][k][1] += noise(c + 21 + 2 * k as u64);
                    }),
                    FaultKind::WristNoise => {
                        (0..6).for_each(|k| m.wrist[arm][k] += noise(c + 40 + k as u64))
                    }
                    FaultKind::EncoderBias => m.q[arm][j] += f.size,
                    FaultKind::PressureBias => {
                        m.pressures[arm][j][0] += f.size;
                        m.pressures[arm][j][1] += f.size;
                    }
                    FaultKind::WristBias => m.wrist[arm][f.axis] += f.size,
                    FaultKind::EncoderFreeze | FaultKind::StrokeFreeze => {
                        if let Some((q, x)) = self.held[i] {
                            if f.kind == FaultKind::EncoderFreeze {
                                m.q[arm][j] = q;
                            } else {
                                m.strokes[arm][j] = x;
                            }
                        }
                    }
                    FaultKind::PressureFreeze => {
                        if let Some((pa, _)) = self.held[i] {
                            m.pressures[arm][j][0] = pa;
                        }
                    }
                    FaultKind::WristDropout => m.wrist[arm] = Default::default(),
                    _ => {}
                }
            }
        }
        m
    }

    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        let t = self.inner.time();
        let mut applied = *commands;
        for (i, f) in self.faults.iter().enumerate() {
            let arm = f.arm();
            let active = f.active(t);
            match f.kind {
                FaultKind::ValveStuck if active => {
                    let held = *self.stuck[i].get_or_insert(self.last[arm][f.joint]);
                    applied[arm][f.joint] = held;
                }
                FaultKind::EncoderFreeze | FaultKind::StrokeFreeze
                    if active && self.held[i].is_none() =>
                {
                    // The reading it freezes at, taken once, at its first tick.
                    let r = self.inner.measurements();
                    self.held[i] = Some((r.q[arm][f.joint], r.strokes[arm][f.joint]));
                }
                FaultKind::PressureFreeze if active && self.held[i].is_none() => {
                    let [pa, pb] = self.inner.measurements().pressures[arm][f.joint];
                    self.held[i] = Some((pa, pb));
                }
                _ => {}
            }
        }
        self.last = applied;
        self.inner.step(&applied)?;
        self.parameters()
    }

    fn truth(&self) -> Truth {
        self.inner.truth()
    }

    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
        // A state set from outside (a rewind, a restart) starts the faults' memory anew: the
        // parameters are restored to what the engine was built with (before the state, whose
        // outputs the engine computes with them), the held readings and stuck valves released,
        // and each fault applies again as the new time reaches it.
        for (i, f) in self.faults.iter().enumerate() {
            match f.kind {
                FaultKind::ValveFlowDrop => self.inner.set_parameter(Parameter::ValveFlowGain {
                    arm: f.arm(),
                    joint: f.joint,
                    factor: 1.0,
                })?,
                FaultKind::SupplyDrop => self
                    .inner
                    .set_parameter(Parameter::SupplyPressure(self.supply))?,
                FaultKind::MassAdded => self.inner.set_parameter(Parameter::Object(self.object))?,
                _ => {}
            }
            self.applied[i] = false;
            self.held[i] = None;
            self.stuck[i] = None;
        }
        self.last = [[0.0; DOF]; 2];
        self.inner.set_state(state, time)?;
        self.parameters()
    }

    fn set_parameter(&mut self, parameter: Parameter) -> Result<(), PlantError> {
        self.inner.set_parameter(parameter)
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self.inner.as_any()
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), PlantError> {
        self.inner.visit_bits(v)?;
        for i in 0..self.faults.len() {
            let name = |f: &'static str| move || format!("faults[{i}].{f}");
            visit_option(v, &name("held"), &mut self.held[i], |v, (q, x)| {
                visit_f64(v, &name("held.angle"), q);
                visit_f64(v, &name("held.stroke"), x);
            });
            visit_option(v, &name("stuck"), &mut self.stuck[i], |v, u| {
                visit_f64(v, &name("stuck.command"), u)
            });
            visit_flag(v, &name("applied"), &mut self.applied[i]);
        }
        visit_f64s(
            v,
            &|| "faults.last_commands".into(),
            self.last.as_flattened_mut(),
        );
        Ok(())
    }

    fn boxed_clone(&self) -> Box<dyn Environment> {
        Box::new(self.clone())
    }

    /// The faults' memory stays as it is (a perturbed state is the same moment of the run,
    /// unlike a rewind through [`Environment::set_state`]).
    fn replace_state(&mut self, state: &PlantState) -> Result<(), PlantError> {
        self.inner.replace_state(state)
    }
}

/// The built-in fault cases `dualarm faults` and the tests run on `paper`: (name, one
/// `[[faults]]` entry), each starting at 4 s, mid-circle.
pub const CASES: &[(&str, &str)] = &[
    (
        "encoder noise burst",
        "kind = \"encoder_noise\"\nstart = 4.0\nduration = 0.5\nsize = 1e-4",
    ),
    (
        "pressure noise burst",
        "kind = \"pressure_noise\"\nstart = 4.0\nduration = 0.5\nsize = 5e5",
    ),
    (
        "wrist noise burst",
        "kind = \"wrist_noise\"\nstart = 4.0\nduration = 0.5\nsize = 200.0",
    ),
    (
        "encoder bias step",
        "kind = \"encoder_bias\"\nstart = 4.0\nduration = 1.0\narm = 1\njoint = 2\nsize = 1e-3",
    ),
    (
        "wrist bias step",
        "kind = \"wrist_bias\"\nstart = 4.0\nduration = 1.0\narm = 1\nsize = 300.0",
    ),
    (
        "stroke sensor frozen",
        "kind = \"stroke_freeze\"\nstart = 4.0\nduration = 0.1\narm = 1\njoint = 2",
    ),
    (
        "encoder frozen",
        "kind = \"encoder_freeze\"\nstart = 4.0\nduration = 0.1\narm = 1\njoint = 2",
    ),
    (
        "pressure sensor frozen",
        "kind = \"pressure_freeze\"\nstart = 4.0\nduration = 0.1\narm = 1\njoint = 2",
    ),
    (
        "pressure bias step",
        "kind = \"pressure_bias\"\nstart = 4.0\nduration = 1.0\narm = 1\njoint = 2\nsize = 2e6",
    ),
    (
        "wrist sensor dropout",
        "kind = \"wrist_dropout\"\nstart = 4.0\nduration = 0.2\narm = 1",
    ),
    (
        "valve flow -30 %",
        "kind = \"valve_flow_drop\"\nstart = 4.0\nduration = 2.0\narm = 1\njoint = 2\nsize = 0.7",
    ),
    (
        "valve stuck",
        "kind = \"valve_stuck\"\nstart = 4.0\nduration = 0.2\narm = 1\njoint = 2",
    ),
    (
        "supply to 150 bar",
        "kind = \"supply_drop\"\nstart = 4.0\nduration = 0.5\nsize = 1.5e7",
    ),
    (
        "50 kg added",
        "kind = \"mass_added\"\nstart = 4.0\nduration = 1.0\nsize = 50.0",
    ),
];

/// The built-in combinations `dualarm faults --combinations` and the tests run on `paper`: two
/// cases of [`CASES`] at once, by name, a sensor's fault and a valve's or the supply's, both at
/// arm 1's J2 where they name a joint. A combination is named by its cases joined with " + ".
pub const COMBINATIONS: &[[&str; 2]] = &[
    ["encoder frozen", "valve flow -30 %"],
    ["stroke sensor frozen", "valve stuck"],
    ["encoder bias step", "supply to 150 bar"],
];

/// The `[[faults]]` entries of the cases named `names` ([`CASES`]); the error names the
/// unknown one.
pub fn case_entries(names: &[&str]) -> Result<Vec<&'static str>, ScenarioError> {
    names
        .iter()
        .map(|name| {
            CASES
                .iter()
                .find(|(n, _)| n == name)
                .map(|&(_, entry)| entry)
                .ok_or_else(|| {
                    ScenarioError::new(
                        "faults",
                        format!("no built-in fault case is called {name:?}"),
                    )
                })
        })
        .collect()
}

/// The scenario `base` (a built-in name) with fault case `entry` ([`CASES`]).
pub fn case_scenario(base: &str, entry: &str) -> Result<crate::Scenario, ScenarioError> {
    cases_scenario(base, &[entry])
}

/// The scenario `base` (a built-in name) with the fault entries `entries`, all at once.
pub fn cases_scenario(base: &str, entries: &[&str]) -> Result<crate::Scenario, ScenarioError> {
    let faults: String = entries
        .iter()
        .map(|e| format!("[[faults]]\n{e}\n"))
        .collect();
    crate::Scenario::from_toml(&format!("extends = \"{base}\"\n{faults}"), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_combination_names_built_in_cases_and_an_unknown_one_is_refused() {
        for pair in COMBINATIONS {
            let entries = case_entries(pair).unwrap();
            let s = cases_scenario("paper", &entries).unwrap();
            assert_eq!(s.spec.faults.len(), 2, "{pair:?}");
        }
        let e = case_entries(&["encoder frozen", "gremlins"]).unwrap_err();
        assert_eq!(e.key, "faults");
        assert!(e.to_string().contains("\"gremlins\""), "{e}");
    }
}
