//! The dual-arm run reaches its plant only through the `Environment` trait: over a wrapper that
//! forwards every call (as a second engine would implement them) it logs the same run, bit for bit.
#![allow(missing_docs)]

use dualarm_model::Measurements;
use dualarm_model::ValveCommands;
use dualarm_model::Wrench;
use dualarm_plant::dynamics::PlantError;
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_plant::state::PlantState;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::plant_setup::rigid_plant;

/// Forwards to the rigid plant and counts the periods stepped.
struct Forwarding {
    inner: RigidPlant,
    steps: usize,
}

impl Environment for Forwarding {
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn measurements(&self) -> Measurements {
        self.inner.measurements()
    }
    fn step(&mut self, commands: &ValveCommands) -> Result<(), PlantError> {
        self.steps += 1;
        self.inner.step(commands)
    }
    fn state(&self) -> PlantState {
        self.inner.state()
    }
    fn set_state(&mut self, state: &PlantState, time: f64) -> Result<(), PlantError> {
        self.inner.set_state(state, time)
    }
    fn grasp_wrenches(&self) -> [Wrench; 2] {
        self.inner.grasp_wrenches()
    }
}

#[test]
fn a_run_over_another_environment_logs_the_same_run() {
    let scenario = Scenario::load("paper").unwrap();
    for kind in ["pc", "cmc"] {
        let mut ours = DualArmRun::new(&scenario, Some(kind)).unwrap();
        let plant = Forwarding {
            inner: rigid_plant(&scenario).unwrap(),
            steps: 0,
        };
        let mut theirs = DualArmRun::with_environment(&scenario, Some(kind), plant).unwrap();
        // Through the velocity step at 2 s.
        assert_eq!(ours.advance(2300), 2300);
        assert_eq!(theirs.advance(2300), 2300);
        assert_eq!(theirs.plant().steps, 2300);
        for ((a, da), (b, db)) in ours.log().channels().zip(theirs.log().channels()) {
            assert_eq!(a.name, b.name);
            let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(da), bits(db), "{kind:?}: {}", a.name);
        }
        assert_eq!(
            ours.log().channels().count(),
            theirs.log().channels().count()
        );
    }
}
