//! The single arm's adaptive VDC (`vdc`): one arm carries its share of the object along the left
//! flange's path (the scenario's `single_arm` table), in a loop of its own
//! ([`crate::single_arm_run`]).

use super::{ControllerEntry, Runs};
use crate::single_arm_run::{CHANNELS, METRICS};

/// The registry's line.
pub const ENTRY: ControllerEntry = ControllerEntry {
    name: "vdc",
    description: "one arm under adaptive VDC, carrying its share of the object (the \
                  single-arm-circle scenario; the exact engine only)",
    channels: CHANNELS,
    metrics: METRICS,
    check_table: super::no_own_table,
    runs: Runs::SingleArm,
};
