//! What the controller sees: encoders, strokes, chamber pressures and the wrist wrenches.
//! No rate is measured; the controller differentiates.

use crate::model::PlantModel;
use crate::state::PlantState;
use dualarm_model::arm_model::CYLINDERS;
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_option};
use dualarm_model::triangle::TriangleState;
use dualarm_model::{ArmMeasurements, DOF, Measurements, Wrench};

/// Reads every sensor at a state whose grasp wrenches are `wrist` (noise-free): any engine's
/// readings, from the state and wrenches it computed.
pub fn measure(model: &PlantModel, s: &PlantState, wrist: &[Wrench; 2]) -> Measurements {
    let triangles = [0, 1].map(|i| model.arms[i].model.cylinder_triangles(&s.arms[i].q));
    measure_at(model, s, wrist, &triangles)
}

/// [`measure`] given each arm's cylinder triangles at the state's angles, as an engine's
/// evaluation there solved them: the strokes are their lengths, not solved again.
pub fn measure_at(
    model: &PlantModel,
    s: &PlantState,
    wrist: &[Wrench; 2],
    triangles: &[[TriangleState; CYLINDERS]; 2],
) -> Measurements {
    Measurements {
        q: [s.arms[0].q, s.arms[1].q],
        strokes: std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                model.arms[i]
                    .stroke_from(j, s.arms[i].q[j], 0.0, &triangles[i])
                    .0
            })
        }),
        pressures: std::array::from_fn(|i| {
            std::array::from_fn(|j| [s.arms[i].actuators[j].pa, s.arms[i].actuators[j].pb])
        }),
        wrist: *wrist,
        // Both arms share one supply (the environment's parameter sets every valve's).
        supply: model.arms[0].actuators[0].model.supply.supply_pressure,
    }
}

/// Noise (standard deviations) and constant biases of the sensors; all zero by default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorModel {
    /// Seed of the noise generator (runs with one seed are bit-identical).
    pub seed: u64,
    /// Encoder noise (rad) and bias (rad).
    pub encoder: (f64, f64),
    /// Stroke noise and bias (m for cylinders, rad for vanes).
    pub stroke: (f64, f64),
    /// Pressure noise and bias (Pa).
    pub pressure: (f64, f64),
    /// Wrist force noise and bias (N), per component.
    pub force: (f64, f64),
    /// Wrist torque noise and bias (N·m), per component.
    pub torque: (f64, f64),
    /// Supply pressure transducer noise and bias (Pa).
    pub supply: (f64, f64),
}

/// Gaussian numbers from SplitMix64 and the Box–Muller transform: deterministic for a seed.
#[derive(Clone, Debug)]
pub struct NoiseSource {
    state: u64,
    spare: Option<f64>,
}

impl NoiseSource {
    /// Visits the generator's state and its spare number, as `{name}.state`, `{name}.spare`.
    pub(crate) fn visit_bits(&mut self, v: &mut dyn BitsVisitor, name: &str) {
        v.word(&|| format!("{name}.state"), &mut self.state);
        visit_option(v, &|| format!("{name}.spare"), &mut self.spare, |v, g| {
            visit_f64(v, &|| format!("{name}.spare"), g)
        });
    }

    /// A source seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal number.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(g) = self.spare.take() {
            return g;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

impl SensorModel {
    /// Applies noise and bias to one arm's ideal measurements (encoders, strokes and pressures
    /// joint by joint, then the wrist's six components).
    /// The supply reading is not touched: [`SensorModel::corrupt_supply`] does it once per sample.
    pub fn corrupt_arm(&self, ideal: &ArmMeasurements, noise: &mut NoiseSource) -> ArmMeasurements {
        let mut m = *ideal;
        let mut add = |v: &mut f64, sensor: (f64, f64)| add_error(v, sensor, noise);
        for j in 0..DOF {
            add(&mut m.q[j], self.encoder);
            add(&mut m.strokes[j], self.stroke);
            add(&mut m.pressures[j][0], self.pressure);
            add(&mut m.pressures[j][1], self.pressure);
        }
        for k in 0..6 {
            add(
                &mut m.wrist[k],
                if k < 3 { self.force } else { self.torque },
            );
        }
        m
    }

    /// Applies noise and bias to the ideal supply reading `p`, after the arms' sensors: a noise
    /// of zero draws no number, so that the other sensors' noise stays what it was without this one.
    pub fn corrupt_supply(&self, p: f64, noise: &mut NoiseSource) -> f64 {
        let mut p = p;
        add_error(&mut p, self.supply, noise);
        p
    }

    /// Applies noise and bias to ideal measurements.
    pub fn corrupt(&self, ideal: &Measurements, noise: &mut NoiseSource) -> Measurements {
        let mut m = *ideal;
        for i in 0..2 {
            let arm = self.corrupt_arm(&m.arm(i), noise);
            m.set_arm(i, &arm);
        }
        m.supply = self.corrupt_supply(m.supply, noise);
        m
    }
}

/// Adds a sensor's `(sigma, bias)` to `v`; a zero sigma draws no number.
fn add_error(v: &mut f64, (sigma, bias): (f64, f64), noise: &mut NoiseSource) {
    *v += bias
        + if sigma > 0.0 {
            sigma * noise.gaussian()
        } else {
            0.0
        };
}
