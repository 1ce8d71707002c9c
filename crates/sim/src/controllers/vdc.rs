//! The single arm's adaptive VDC (`vdc`): one arm carries its share of the object along the left
//! flange's path (the scenario's `single_arm` table), in a loop of its own
//! ([`crate::single_arm_run`]).

use super::{ControllerEntry, Runs};
use crate::dual_arm_run::metric::RAMP_IN;
use crate::metrics::PAYLOAD_MASS_FINAL;
use crate::single_arm_run::CHANNELS;

/// The registry's line.
pub const ENTRY: ControllerEntry = ControllerEntry {
    name: "vdc",
    description: "adaptive VDC of one arm carrying a payload (scenarios with a single_arm table)",
    channels: CHANNELS,
    metrics: &[&PAYLOAD_MASS_FINAL, &RAMP_IN],
    check_table: super::no_own_table,
    runs: Runs::SingleArm,
};
