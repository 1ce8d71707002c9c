//! Separate position control (`dualarm_vdc_core::pc`), two registry lines:
//!
//! - `pc`, the paper's baseline: each arm's adaptive VDC with half the initial object estimate
//!   held fixed in its last body. Its own table `[controller.pc]` may say `payload = "none"`: the
//!   PC with no object model at all.
//! - `pc-adaptive`, a baseline stronger than the paper's: the same arms adapting their half
//!   payloads. Logs and scores those payload estimates.

use super::{Controller, ControllerEntry, ControllerSetup, RunFacts, Runs};
use crate::log::{Channel, Log};
use crate::metrics::{Metrics, PAYLOAD_MASS_FINAL};
use crate::snapshot::{StateVisitor, visit_arm_controller, visit_arm_controller_bits};
use dualarm_model::DOF;
use dualarm_model::bits::{BitsVisitor, visit_f64, visit_option};
use dualarm_vdc_core::dual_arm::DualArmController;
use dualarm_vdc_core::nominal::GainsError;
use dualarm_vdc_core::pc::{Pc, PcPayload};

/// The paper's PC.
pub const PAPER: ControllerEntry = ControllerEntry {
    name: "pc",
    description: "separate position control as the paper's baseline: each arm's adaptive VDC with \
                  half the initial object estimate held fixed ([controller.pc] payload = \"none\": \
                  no object model)",
    channels: &[],
    metrics: &[],
    check_table,
    runs: Runs::DualArm(build_paper),
};

/// PC whose arms adapt their payloads.
pub const ADAPTIVE: ControllerEntry = ControllerEntry {
    name: "pc-adaptive",
    description: "separate position control stronger than the paper's: each arm adapts its half \
                  of the object as payload",
    channels: CHANNELS,
    metrics: &[&PAYLOAD_MASS_FINAL],
    check_table: super::no_own_table,
    runs: Runs::DualArm(build_adaptive),
};

// pc-adaptive's: the paper's PC logs none, its payload does not change.
crate::log::declare_channels! {
    payload_mass_estimates: "payload_mass_estimates", [2], "kg", "each arm's estimate of the payload mass in its last body (the link's nominal mass taken off)";
}

/// `[controller.pc] payload`: what each arm of the paper's PC carries.
fn payload(own: Option<&toml::Table>) -> Result<PcPayload, GainsError> {
    match own.and_then(|t| t.get("payload")) {
        None => Ok(PcPayload::Fixed),
        Some(toml::Value::String(s)) if s == "half-estimate" => Ok(PcPayload::Fixed),
        Some(toml::Value::String(s)) if s == "none" => Ok(PcPayload::None),
        Some(_) => Err(GainsError {
            key: "payload",
            message: "must be \"half-estimate\" (half the initial object estimate, held fixed; \
                      the default) or \"none\" (no object model)",
        }),
    }
}

fn check_table(own: &toml::Table) -> Result<(), GainsError> {
    if own.keys().any(|k| k != "payload") {
        return Err(GainsError {
            key: "",
            message: "the paper's PC has one key of its own, payload (\"half-estimate\" or \
                      \"none\"); its gains live in the shared tables",
        });
    }
    payload(Some(own)).map(|_| ())
}

#[derive(Clone)]
struct PcRun {
    pc: Pc,
    /// Each arm's last-link mass in the nominal model, before the payload is added (kg).
    link_mass_nominal: [f64; 2],
    /// Both arms' payload estimates summed, at the last tick observed (kg).
    final_payload: Option<f64>,
}

fn build(s: &ControllerSetup<'_>, payload: PcPayload) -> Box<dyn Controller> {
    let nominal = s.gains.uncertainty.inertia;
    Box::new(PcRun {
        pc: Pc::new(s.arms, s.grasp, s.gains, payload, s.dt, &s.first),
        link_mass_nominal: [0, 1].map(|i| nominal * s.arms[i].model.links[DOF - 1].body.mass),
        final_payload: None,
    })
}

fn build_paper(s: &ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError> {
    Ok(build(s, payload(s.own_table)?))
}

fn build_adaptive(s: &ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError> {
    Ok(build(s, PcPayload::Adapted))
}

impl Controller for PcRun {
    fn control(&mut self) -> &mut dyn DualArmController {
        &mut self.pc
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn states(&self, v: &mut dyn StateVisitor) {
        // Visited on a copy: the visit takes the states mutably, and the state is plain data.
        let mut s = self.pc.state;
        for (i, arm) in s.arms.iter_mut().enumerate() {
            visit_arm_controller(v, i + 1, arm);
        }
    }

    fn set_states(&mut self, v: &mut dyn StateVisitor) {
        for (i, arm) in self.pc.state.arms.iter_mut().enumerate() {
            visit_arm_controller(v, i + 1, arm);
        }
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        for (i, arm) in self.pc.state.arms.iter_mut().enumerate() {
            visit_arm_controller_bits(v, i + 1, arm);
        }
        visit_option(
            v,
            &|| "final_payload".into(),
            &mut self.final_payload,
            |v, p| visit_f64(v, &|| "final_payload".into(), p),
        );
    }

    fn log(&self, channels: &[Channel], log: &mut Log) {
        // The paper's PC declares no channels: its payload does not change.
        if channels.is_empty() {
            return;
        }
        let s = &self.pc.state;
        let p = [0, 1].map(|i| s.arms[i].bodies[DOF - 1][0] - self.link_mass_nominal[i]);
        log.push(Channels::of(channels).payload_mass_estimates, &p);
    }

    fn observe(&mut self, channels: &[Channel], log: &Log, _t: f64, _run: &RunFacts) {
        if channels.is_empty() {
            return;
        }
        let p = log.pending(Channels::of(channels).payload_mass_estimates);
        self.final_payload = Some(p[0] + p[1]);
    }

    fn metrics(&self, _run: &RunFacts, out: &mut Metrics) {
        if let Some(p) = self.final_payload {
            out.number(&PAYLOAD_MASS_FINAL, p);
        }
    }
}
