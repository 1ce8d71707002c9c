//! The paper's PC baseline (a fixed half payload while the links adapt; the adaptive and the
//! model-free variants beside it) and eq. (20)'s d/dt ^O V_r at the velocity step.
#![allow(missing_docs)]

use dualarm_model::regressor::regressor;
use dualarm_model::{DOF, Twist};
use dualarm_plant::environment::Environment;
use dualarm_sim::Scenario;
use dualarm_sim::controllers::ControlledMachine;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::environment;
use dualarm_vdc_core::dual_arm::DualArmController;
use dualarm_vdc_core::gains::ControllerSpec;
use dualarm_vdc_core::nominal::{initial_object, object_controller};
use dualarm_vdc_core::object_controller::{ObjectDesired, ObjectMeasured, RequiredRate};
use dualarm_vdc_core::pc::{Pc, PcPayload};
use nalgebra::{Rotation3, Vector3};

fn paper() -> (Scenario, ControlledMachine, ControllerSpec) {
    let scenario = Scenario::load("paper").unwrap();
    let machine = ControlledMachine::of(&Setup::build(&scenario).unwrap());
    let gains = scenario.spec.controller.clone();
    (scenario, machine, gains)
}

/// Holds {O} where it starts for `seconds` under `pc`, on the scenario's plant.
fn hold(scenario: &Scenario, pc: &mut Pc, seconds: f64) {
    let mut plant = environment(&Setup::build(scenario).unwrap()).unwrap();
    let start = plant.truth().object;
    let desired = ObjectDesired::at_rest(start.position, start.orientation.to_rotation_matrix());
    while plant.time() < seconds {
        let m = plant.measurements();
        let tick = pc.tick(&[m.arm(0), m.arm(1)], &desired);
        plant.step(&tick.commands()).unwrap();
    }
}

#[test]
fn the_papers_pc_holds_half_the_estimate_fixed_while_the_links_adapt() {
    let (scenario, machine, gains) = paper();
    let first = {
        let plant = environment(&Setup::build(&scenario).unwrap()).unwrap();
        let m = plant.measurements();
        [m.arm(0), m.arm(1)]
    };
    let build = |p| Pc::new(&machine.arms, machine.grasp, &gains, p, machine.dt, &first);
    let (mut fixed, mut adapted, none) = (
        build(PcPayload::Fixed),
        build(PcPayload::Adapted),
        build(PcPayload::None),
    );
    let half = initial_object(&gains).mass / 2.0;
    for i in 0..2 {
        let link = fixed.state.arms[i].bodies[DOF - 1];
        let payload = fixed.controller.arms[i].fixed_payload.unwrap();
        // The same half payload, carried apart from the link (fixed) or inside it (adapted):
        // θ is not minimal (13 numbers for 10), so compare the wrenches Y θ they give, at
        // V_r = V (where Y θ is the body's physical wrench, additive over welded bodies).
        let combined = adapted.state.arms[i].bodies[DOF - 1];
        for k in 0..5 {
            let v = |a: f64| Twist::from_fn(|j, _| ((j + 1) as f64 * a + k as f64).sin());
            let omega = Vector3::new(v(1.0)[3], v(1.0)[4], v(1.0)[5]);
            let y = regressor(&v(1.0), &v(2.0), &omega, &v(3.0).xyz());
            let (split, welded) = (y * (link + payload), y * combined);
            assert!(
                (split - welded).amax() < 1e-9 * welded.amax(),
                "{split} {welded}"
            );
        }
        assert!((payload[0] - half).abs() < 1e-12);
        assert!(adapted.controller.arms[i].fixed_payload.is_none());
        assert!(none.controller.arms[i].fixed_payload.is_none());
        assert_eq!(none.state.arms[i].bodies[DOF - 1], link);
    }
    let start = fixed.state.arms[0].bodies[DOF - 1];
    hold(&scenario, &mut fixed, 1.5);
    hold(&scenario, &mut adapted, 1.5);
    for i in 0..2 {
        let link = fixed.state.arms[i].bodies[DOF - 1];
        let combined = adapted.state.arms[i].bodies[DOF - 1];
        println!(
            "arm {i}: last link {:.3} → {:.3} kg (fixed payload), {:.3} kg with the adapted payload",
            start[0], link[0], combined[0]
        );
        // The links adapt under both...
        assert!(
            (link - start).amax() > 1e-6,
            "the paper's PC froze its links"
        );
        // ...but only the adaptive PC moves the payload's share: the fixed one's last-link mass
        // stays within its bounds around the link's own nominal mass, far below link + half.
        let bound = machine.arms[i].model.links[DOF - 1].body.mass * 2.0;
        assert!(
            link[0] < bound && combined[0] > bound,
            "{} {}",
            link[0],
            combined[0]
        );
    }
}

#[test]
fn eq_20_differentiates_the_whole_required_velocity_through_the_step() {
    let (_, machine, gains) = paper();
    let g = machine.arms[0].model.gravity;
    let (mut c, theta) = object_controller(&gains, machine.grasp, g, machine.dt).unwrap();
    assert_eq!(c.required_rate, RequiredRate::Filtered, "the default");
    let step = 0.157;
    // At rest at the desired pose; ẏ_d steps from 0 to 0.157 m/s at tick 100.
    let at = |k: usize| ObjectDesired {
        velocity: Vector3::new(0.0, if k >= 100 { step } else { 0.0 }, 0.0),
        ..ObjectDesired::at_rest(Vector3::zeros(), Rotation3::identity())
    };
    let measured = ObjectMeasured {
        position: Vector3::zeros(),
        rotation: Rotation3::identity(),
        twist: Default::default(),
        wrist: Default::default(),
        arm_feedback: Default::default(),
    };
    let integral = |c: &dualarm_vdc_core::object_controller::ObjectController| {
        let mut s = c.start(theta);
        let mut area = 0.0;
        let mut peak = 0.0_f64;
        for k in 0..600 {
            let tick = c.tick(&mut s, &measured, &at(k));
            area += tick.required_twist_rate[1] * machine.dt;
            peak = peak.max(tick.required_twist_rate[1]);
        }
        (area, peak)
    };
    let (area, peak) = integral(&c);
    println!("filtered: ∫ d/dt v_r,y dt = {area:.5} m/s, peak {peak:.3} m/s²");
    // The derivative of a step integrates to the step (the filter has unit gain at low
    // frequency); its peak is the step times about the filter's bandwidth.
    assert!((area - step).abs() < 0.01 * step, "{area}");
    assert!(
        peak > 0.157 * 2.0 * std::f64::consts::PI * gains.filters.required_rate_cutoff_hz * 0.2
    );
    c.required_rate = RequiredRate::AnalyticFeedforward;
    let (area, _) = integral(&c);
    // ẍ_d = 0 and ω = 0: the analytic form sees no step at all.
    assert!(area.abs() < 1e-12, "{area}");
}
