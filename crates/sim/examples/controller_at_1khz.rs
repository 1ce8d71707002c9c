//! What a machine's control computer would run, without Python: the CMC controller of
//! `dualarm-vdc-core`, built from a scenario file's machine description and gains, started from the first sensor readings, then one tick per 1 ms period with fresh
//! readings in and valve commands out. The simulated plant stands in for the machine's I/O here;
//! the controller reads only its sensors.
//!
//! `cargo run --release -p dualarm-sim --example controller_at_1khz [SCENARIO]`

use dualarm_plant::environment::Environment;
use dualarm_sim::controllers::ControlledMachine;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::rigid_plant;
use dualarm_vdc_core::cmc::Cmc;
use dualarm_vdc_core::dual_arm::DualArmController;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "paper".into());
    let setup = Setup::load(&name)?;
    let scenario = setup.scenario();
    let path = setup.path();
    let mut machine = rigid_plant(&setup)?;
    let first = machine.measurements();
    // The controller knows the machine's description and its gains, nothing of the plant.
    let arms = ControlledMachine::of(&setup);
    let mut controller = Cmc::new(
        &arms.arms,
        arms.grasp,
        &scenario.spec.controller,
        arms.dt,
        &[first.arm(0), first.arm(1)],
    )?;
    let ticks = 3000;
    let (mut worst_tick, mut largest_error) = (0.0_f64, 0.0_f64);
    for k in 0..ticks {
        let m = machine.measurements();
        let desired = path.at(k as f64 * 1e-3);
        let begin = Instant::now();
        let out = controller.tick(&[m.arm(0), m.arm(1)], &desired);
        worst_tick = worst_tick.max(begin.elapsed().as_secs_f64());
        // The controller's own estimate of {O}, as the machine would know it.
        largest_error = largest_error.max((desired.position - out.object_position).amax());
        machine.step(&out.commands())?;
    }
    println!(
        "{name}: {ticks} ticks of CMC; the controller's estimate of {{O}} stayed within {:.2} mm of \
         the path; slowest tick {:.1} µs",
        1e3 * largest_error,
        1e6 * worst_tick
    );
    Ok(())
}
