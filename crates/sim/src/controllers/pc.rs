//! Separate position control (`pc`): each arm's VDC tracks the object's desired pose composed with
//! its grasp, carrying half the object estimate as its payload, which it adapts
//! (`dualarm_vdc_core::pc`). Logs and scores that payload estimate.

use super::{Controller, ControllerSetup, Entry, RunFacts};
use crate::log::{Channel, ChannelSpec, Log};
use crate::metrics::{Metrics, PAYLOAD_MASS_FINAL};
use dualarm_model::DOF;
use dualarm_vdc_core::dual_arm::DualArmController;
use dualarm_vdc_core::nominal::GainsError;
use dualarm_vdc_core::pc::Pc;

/// The registry's line.
pub const ENTRY: Entry = Entry {
    name: "pc",
    description: "separate position control: each arm's adaptive VDC with half the object as payload",
    channels: &[&PAYLOAD_MASS],
    metrics: &[&PAYLOAD_MASS_FINAL],
    check_table: super::no_own_table,
    build,
};

const PAYLOAD_MASS: ChannelSpec = ChannelSpec {
    name: "payload_mass_estimates",
    shape: &[2],
    unit: "kg",
    description: "each arm's estimate of the payload mass in its last body (the link's nominal mass taken off)",
};

struct PcRun {
    pc: Pc,
    /// Each arm's last-link mass in the nominal model, before the payload is added (kg).
    link_mass_nominal: [f64; 2],
}

fn build(s: &ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError> {
    let nominal = s.gains.uncertainty.inertia;
    Ok(Box::new(PcRun {
        pc: Pc::new(s.arms, s.grasp, s.gains, s.dt, &s.first),
        link_mass_nominal: [0, 1].map(|i| nominal * s.arms[i].model.links[DOF - 1].body.mass),
    }))
}

impl Controller for PcRun {
    fn control(&mut self) -> &mut dyn DualArmController {
        &mut self.pc
    }

    fn log(&self, channels: &[Channel], log: &mut Log) {
        let s = &self.pc.state;
        let p = [0, 1].map(|i| s.arms[i].bodies[DOF - 1][0] - self.link_mass_nominal[i]);
        log.push(channels[0], &p);
    }

    fn metrics(&self, channels: &[Channel], log: &Log, _run: &RunFacts, out: &mut Metrics) {
        let p = log.row(channels[0], log.rows() - 1);
        out.number(&PAYLOAD_MASS_FINAL, p[0] + p[1]);
    }
}
