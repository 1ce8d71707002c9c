//! What a user can look up without running anything: every metric and every log channel some run
//! reports, with the runs (controller names) that report it. Derived from the declarations the
//! runs compute and log with, so the listing cannot drift from what a run writes.

use crate::controllers::REGISTRY;
use crate::dual_arm_run::{CHANNELS as DUAL_CHANNELS, metric as dual};
use crate::log::ChannelSpec;
use crate::metrics::{MetricSpec, TRACKING};
use crate::single_arm_run::{CHANNELS as SINGLE_CHANNELS, PAYLOAD_MASS_FINAL};

/// A declaration and the runs that report it (`vdc` and the dual-arm registry's names).
#[derive(Clone, Debug, PartialEq)]
pub struct Listed<T: 'static> {
    /// The declaration (the first one, where several runs declare the same key).
    pub spec: &'static T,
    /// The controllers whose runs report it.
    pub runs: Vec<&'static str>,
}

fn add<T>(out: &mut Vec<Listed<T>>, key: fn(&T) -> &str, specs: &[&'static T], run: &'static str) {
    for s in specs {
        match out.iter_mut().find(|l| key(l.spec) == key(s)) {
            Some(l) if !l.runs.contains(&run) => l.runs.push(run),
            Some(_) => {}
            None => out.push(Listed {
                spec: s,
                runs: vec![run],
            }),
        }
    }
}

/// Every metric, in the order runs report them.
pub fn metrics() -> Vec<Listed<MetricSpec>> {
    let mut out = Vec::new();
    let key: fn(&MetricSpec) -> &str = |m| m.key;
    add(&mut out, key, TRACKING, "vdc");
    add(&mut out, key, &[&PAYLOAD_MASS_FINAL, &dual::RAMP_IN], "vdc");
    for e in REGISTRY {
        add(&mut out, key, TRACKING, e.name);
        add(&mut out, key, dual::ALL, e.name);
        add(&mut out, key, e.metrics, e.name);
    }
    out
}

/// Every log channel, in the order runs log them.
pub fn channels() -> Vec<Listed<ChannelSpec>> {
    let mut out = Vec::new();
    let key: fn(&ChannelSpec) -> &str = |c| c.name;
    add(&mut out, key, SINGLE_CHANNELS, "vdc");
    for e in REGISTRY {
        add(&mut out, key, DUAL_CHANNELS, e.name);
        add(&mut out, key, e.channels, e.name);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_listed_once_with_every_run_that_reports_them() {
        let m = metrics();
        let find = |k: &str| m.iter().find(|l| l.spec.key == k).unwrap();
        assert_eq!(find("position_error_max_m").runs, ["vdc", "pc", "cmc"]);
        assert_eq!(find("payload_mass_estimate_final_kg").runs, ["vdc", "pc"]);
        assert_eq!(find("mass_converged").runs, ["cmc"]);
        let mut keys: Vec<_> = m.iter().map(|l| l.spec.key).collect();
        keys.dedup();
        assert_eq!(keys.len(), m.len());
        let c = channels();
        let find = |k: &str| c.iter().find(|l| l.spec.name == k).unwrap();
        assert_eq!(find("time").runs, ["vdc", "pc", "cmc"]);
        assert_eq!(find("mass_estimate").runs, ["cmc"]);
        assert_eq!(find("true_grasp_wrenches").spec.shape, [2, 6]);
    }
}
