//! The controller tick and the whole closed-loop tick allocate nothing (a counting allocator).
#![allow(missing_docs)]

use dualarm_model::{Twist, Wrench};
use dualarm_plant::single_arm::ArmEnvironment;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::setup::Setup;
use dualarm_sim::single_arm_run::SingleArmRun;
use dualarm_vdc_core::arm_controller::FlangeCommand;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: the test harness runs tests (and prints their results) on other threads at the
    // same time, and a process-wide counter would count their allocations too. The loop under
    // test runs on the calling thread and spawns none, so nothing it allocates escapes the count.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down may still free or allocate after its locals are gone.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticks_do_not_allocate() {
    let scenario = Scenario::load("single-arm-circle").unwrap();
    let mut run = SingleArmRun::new(&Setup::build(&scenario).unwrap()).unwrap();
    run.advance(1900);
    let controller = run.controller().clone();
    let mut state = *run.controller_state();
    let m = run.plant().measurements();
    let pose = run.plant().flange_pose();
    let command = FlangeCommand::Pose {
        pose,
        twist: Twist::new(0.0, 0.1, 0.0, 0.0, 0.0, 0.0),
    };
    let before = allocations();
    let mut sum = 0.0;
    for _ in 0..100 {
        sum += controller
            .tick(&mut state, &m, &command, &Wrench::zeros())
            .commands[1];
    }
    let controller_allocations = allocations() - before;
    // From 1.9 s through the velocity step at 2 s into the circle: plant, controller and log.
    let before = allocations();
    assert_eq!(run.advance(500), 500);
    let loop_allocations = allocations() - before;
    assert!(sum.is_finite());
    assert_eq!(controller_allocations, 0, "controller tick allocated");
    assert_eq!(loop_allocations, 0, "closed-loop tick allocated");
}

#[test]
fn dual_arm_ticks_do_not_allocate() {
    use dualarm_sim::dual_arm_run::DualArmRun;
    let scenario = Scenario::load("paper").unwrap();
    let dual = dualarm_sim::controllers::REGISTRY
        .iter()
        .filter(|e| e.is_dual_arm());
    for kind in dual.map(|e| e.name) {
        let mut run = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
        run.advance(1900);
        let before = allocations();
        // Through the velocity step at 2 s: plant, both arms, the object level and the log.
        assert_eq!(run.advance(300), 300);
        assert_eq!(allocations() - before, 0, "{kind:?} allocated");
    }
}

#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1.0_f64; 16]);
    assert!(allocations() > before && v.len() == 16);
}

#[test]
fn controller_state_is_send_and_copy() {
    fn send<T: Send + Copy>() {}
    fn send_sync<T: Send + Sync>() {}
    send::<dualarm_vdc_core::arm_controller::ArmControllerState>();
    send_sync::<dualarm_vdc_core::arm_controller::ArmController>();
}
