//! The timings of the speed report (`dualarm bench`): the controller tick, the plant's control
//! period and the whole closed loop, each in the configuration the accuracy tests pass, timed
//! over repeats on the user's machine. The project's quoted figures are criterion's medians
//! (`benches/`), which set their cases up through [`tick_case`] and [`plant_case`] too.

use crate::ScenarioError;
use crate::closed_loop::ClosedLoop;
use crate::controllers::{self, ControlledMachine, Controller, Runs};
use crate::dual_arm_run::DualArmRun;
use crate::setup::Setup;
use crate::setup::plant::engine;
use dualarm_model::ArmMeasurements;
use dualarm_plant::environment::Environment;
use dualarm_vdc_core::dual_arm::DualTick;
use dualarm_vdc_core::object_controller::ObjectDesired;
use std::hint::black_box;
use std::time::Instant;

/// A dual-arm controller in a moving state, with the readings and the desired motion of its
/// next tick: what a tick benchmark repeats.
pub struct TickCase {
    /// The controller, `ticks_in` ticks into its run.
    pub control: Box<dyn Controller>,
    /// Both arms' readings at that tick.
    pub readings: [ArmMeasurements; 2],
    /// The desired motion of {O} at that tick.
    pub desired: ObjectDesired,
}

/// The dual-arm controller `kind` driven `ticks_in` ticks along `setup`'s path over its plant, as
/// a run drives it, so that every filter, estimate and the IK are in a moving state.
pub fn tick_case(setup: &Setup, kind: &str, ticks_in: usize) -> Result<TickCase, ScenarioError> {
    let scenario = setup.scenario();
    let entry = controllers::entry(kind)?;
    let Runs::DualArm(build) = entry.runs else {
        return Err(ScenarioError::new(
            "controller.kind",
            format!("{kind:?} runs one arm: the tick case is a dual-arm controller's"),
        ));
    };
    let machine = ControlledMachine::of(setup);
    let mut plant = plant_case(setup)?;
    let path = setup.path();
    let m = plant.measurements();
    let own_table = scenario.controller_tables.get(kind);
    let controller_setup =
        machine.setup(&scenario.spec.controller, own_table, [m.arm(0), m.arm(1)]);
    let mut control = build(&controller_setup).map_err(|e| ScenarioError::new(e.key, e.message))?;
    for _ in 0..ticks_in {
        let m = plant.measurements();
        let out = control
            .control()
            .tick(&[m.arm(0), m.arm(1)], &path.at(plant.time()));
        plant
            .step(&out.commands())
            .map_err(|e| ScenarioError::new("", format!("the plant failed: {e}")))?;
    }
    let m = plant.measurements();
    Ok(TickCase {
        control,
        readings: [m.arm(0), m.arm(1)],
        desired: path.at(plant.time()),
    })
}

/// The plant of `setup` on the engine it names, at rest: with its valves closed it rings but
/// stays bounded however many periods a benchmark steps it.
pub fn plant_case(setup: &Setup) -> Result<Box<dyn Environment>, ScenarioError> {
    (engine(&setup.scenario().spec.plant.engine)?.build)(setup)
}

/// Median, smallest and largest of the repeats (µs, or s for a whole run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// The median over the repeats.
    pub median: f64,
    /// The fastest repeat.
    pub min: f64,
    /// The slowest repeat.
    pub max: f64,
}

impl Timing {
    fn of(mut samples: Vec<f64>) -> Self {
        samples.sort_by(f64::total_cmp);
        let n = samples.len();
        let median = if n % 2 == 1 {
            samples[n / 2]
        } else {
            0.5 * (samples[n / 2 - 1] + samples[n / 2])
        };
        Self {
            median,
            min: samples[0],
            max: samples[n - 1],
        }
    }
}

/// The speed report of one scenario and controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedReport {
    /// One controller tick (µs), both arms and the object.
    pub control_tick_us: Timing,
    /// One control period of the plant, valves closed (µs).
    pub plant_period_us: Timing,
    /// One tick of the closed loop (plant, controller, watch, log), over whole runs (µs).
    pub closed_loop_tick_us: Timing,
    /// One whole run (s).
    pub run_s: Timing,
    /// Simulated time over wall time, for the median run.
    pub realtime_factor: f64,
    /// Derivative evaluations per control period on the exact engine (the step's stages and the
    /// sensor read, whose evaluation serves as the next period's first stage; stage 3 reuses
    /// stage 2's position work); rapier steps per period on the rapier engine.
    pub evaluations_per_period: usize,
    /// The engine timed (`plant.engine`).
    pub engine: String,
    /// Ticks per run.
    pub ticks: usize,
}

/// Times `kind` on `scenario`: `repeats` batches of 1000 controller ticks and of 200 plant
/// periods, and `runs` whole runs.
pub fn report(
    setup: &Setup,
    kind: &str,
    repeats: usize,
    runs: usize,
) -> Result<SpeedReport, ScenarioError> {
    let (repeats, runs) = (repeats.max(1), runs.max(1));
    let scenario = setup.scenario();
    let mut case = tick_case(setup, kind, 3000)?;
    let per_batch = |n: usize, mut f: Box<dyn FnMut() + '_>| -> Timing {
        Timing::of(
            (0..repeats)
                .map(|_| {
                    let start = Instant::now();
                    for _ in 0..n {
                        f();
                    }
                    1e6 * start.elapsed().as_secs_f64() / n as f64
                })
                .collect(),
        )
    };
    // The tick is written into one kept between periods, as a machine's loop keeps it.
    let mut out = DualTick::default();
    let control_tick_us = per_batch(
        1000,
        Box::new(|| {
            case.control
                .control()
                .tick_into(black_box(&case.readings), &case.desired, &mut out);
            black_box(&out);
        }),
    );
    let mut plant = plant_case(setup)?;
    let closed = [[0.0; 7]; 2];
    let plant_period_us = per_batch(
        200,
        Box::new(|| {
            let _ = black_box(plant.step(black_box(&closed)));
        }),
    );
    let mut walls = Vec::with_capacity(runs);
    let mut ticks = 0;
    for _ in 0..runs {
        let (wall, n) = timed_run(setup, kind)?;
        walls.push(wall);
        ticks = n;
    }
    let run_s = Timing::of(walls.clone());
    let closed_loop_tick_us = Timing::of(walls.iter().map(|w| 1e6 * w / ticks as f64).collect());
    let model = setup.plant();
    Ok(SpeedReport {
        control_tick_us,
        plant_period_us,
        closed_loop_tick_us,
        realtime_factor: ticks as f64 * model.settings.control_period / run_s.median,
        evaluations_per_period: if scenario.spec.plant.engine == "rapier" {
            let p = &scenario.spec.plant;
            (p.control_period / p.rapier.step).round() as usize
        } else {
            // Four stages per integrator step and one for the sensors' read, less the first stage,
            // which is the last period's read with the spools' rates redone.
            4 * model.settings.substeps
        },
        engine: scenario.spec.plant.engine.clone(),
        run_s,
        ticks,
    })
}

/// One whole closed-loop run of `kind` on `scenario` (plant, controller, watch, log), timed from
/// its first tick to its last: the wall time (s) and the ticks run. A comparison that times
/// another engine beside it pairs each of its own timings with one of these, so that both see
/// the machine in the same state.
pub fn timed_run(setup: &Setup, kind: &str) -> Result<(f64, usize), ScenarioError> {
    let mut r = DualArmRun::new(setup, Some(kind))?;
    let start = Instant::now();
    r.advance(usize::MAX);
    Ok((start.elapsed().as_secs_f64(), r.log().ticks()))
}

/// What [`instruction_batch`] repeats: one of the three things the report times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counted {
    /// Plant periods with the valves closed, from rest ([`plant_case`]).
    PlantPeriod,
    /// Controller ticks on the readings of [`tick_case`] 500 ticks in.
    ControlTick,
    /// Ticks of a whole closed-loop run (plant, controller, watch, log) from its start.
    ClosedLoopTick,
}

impl Counted {
    /// The name `dualarm bench --instructions` reports it under.
    pub fn parse(name: &str) -> Result<Self, ScenarioError> {
        match name {
            "plant_period" => Ok(Self::PlantPeriod),
            "control_tick" => Ok(Self::ControlTick),
            "closed_loop_tick" => Ok(Self::ClosedLoopTick),
            _ => Err(ScenarioError::new(
                "what",
                format!(
                    "must be \"plant_period\", \"control_tick\" or \"closed_loop_tick\", got {name:?}"
                ),
            )),
        }
    }
}

/// Sets up `what` for `kind` on `setup` and runs `n` of it, for an instruction counter: callgrind
/// collecting inside this function only (`--toggle-collect`), twice with different `n`, so that
/// the set-up, counted in both, cancels in the difference. Never inlined, so that its name stays
/// in the binary.
#[inline(never)]
pub fn instruction_batch(
    setup: &Setup,
    kind: &str,
    what: Counted,
    n: usize,
) -> Result<(), ScenarioError> {
    match what {
        Counted::PlantPeriod => {
            let mut plant = plant_case(setup)?;
            let closed = [[0.0; 7]; 2];
            for _ in 0..n {
                let _ = black_box(plant.step(black_box(&closed)));
            }
        }
        Counted::ControlTick => {
            let mut case = tick_case(setup, kind, 500)?;
            let mut out = DualTick::default();
            for _ in 0..n {
                case.control.control().tick_into(
                    black_box(&case.readings),
                    &case.desired,
                    &mut out,
                );
                black_box(&out);
            }
        }
        Counted::ClosedLoopTick => {
            let mut r = DualArmRun::new(setup, Some(kind))?;
            black_box(r.advance(n));
        }
    }
    Ok(())
}
