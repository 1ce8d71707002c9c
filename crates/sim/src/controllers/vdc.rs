//! The single arm's adaptive VDC (`vdc`): one arm carries its share of the object along the left
//! flange's path (the scenario's `single_arm` table), in a loop of its own
//! ([`crate::single_arm_run`]).

use super::{ControllerEntry, Runs};
use crate::single_arm_run::{CHANNELS, METRICS};

/// The registry's line.
pub const ENTRY: ControllerEntry = ControllerEntry {
    name: "vdc",
    description: "adaptive VDC of one arm carrying a payload (scenarios with a single_arm table)",
    channels: CHANNELS,
    metrics: METRICS,
    check_table: super::no_own_table,
    runs: Runs::SingleArm,
};
