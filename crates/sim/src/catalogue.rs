//! What a user can look up without running anything: every metric and every log channel some run
//! reports, with the runs (controller names) that report it. Derived from the declarations the
//! runs compute and log with, so the listing cannot drift from what a run writes.

use crate::controllers::{REGISTRY, Runs};
use crate::dual_arm_run::{CHANNELS as DUAL_CHANNELS, contact, metric as dual};
use crate::log::ChannelSpec;
use crate::metrics::{MetricSpec, TRACKING, TRUE_MASS};

/// A declaration and the runs that report it (the registry's names). Runs that
/// declare the same name alike share an entry; a name declared differently (the single arm's
/// `pressures` has one arm's shape) has one entry per declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Listed<T: 'static> {
    /// The declaration.
    pub spec: &'static T,
    /// The controllers whose runs report it.
    pub runs: Vec<&'static str>,
}

fn add<T: PartialEq>(out: &mut Vec<Listed<T>>, specs: &[&'static T], run: &'static str) {
    for s in specs {
        match out.iter_mut().find(|l| l.spec == *s) {
            Some(l) if !l.runs.contains(&run) => l.runs.push(run),
            Some(_) => {}
            None => out.push(Listed {
                spec: s,
                runs: vec![run],
            }),
        }
    }
}

/// Every metric, in the order runs report them; a key has one declaration.
pub fn metrics() -> Vec<Listed<MetricSpec>> {
    let mut out = Vec::new();
    for e in REGISTRY {
        add(&mut out, TRACKING, e.name);
        // A single-arm entry declares all of its run's own metrics; a dual-arm one those beyond
        // the dual-arm run's.
        if e.is_dual_arm() {
            add(&mut out, dual::ALL, e.name);
            add(&mut out, crate::clearance::METRICS, e.name);
        }
        add(&mut out, e.metrics, e.name);
        add(&mut out, &[&TRUE_MASS], e.name);
    }
    out
}

/// Every log channel, in the order runs log them (the contact channels only with supports, the
/// sensor monitor's only with `monitor.enabled`).
pub fn channels() -> Vec<Listed<ChannelSpec>> {
    let mut out = Vec::new();
    for e in REGISTRY {
        match e.runs {
            Runs::SingleArm => {
                add(&mut out, e.channels, e.name);
                add(
                    &mut out,
                    crate::sensor_monitor::channels::one_arm::CHANNELS,
                    e.name,
                );
            }
            Runs::DualArm(_) => {
                add(&mut out, DUAL_CHANNELS, e.name);
                add(&mut out, e.channels, e.name);
                add(&mut out, contact::CHANNELS, e.name);
                add(&mut out, crate::sensor_monitor::channels::CHANNELS, e.name);
            }
        }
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
        assert_eq!(
            find("position_error_max_m").runs,
            ["vdc", "pc", "pc-adaptive", "cmc"]
        );
        assert_eq!(
            find("payload_mass_estimate_final_kg").runs,
            ["vdc", "pc-adaptive"]
        );
        assert_eq!(find("mass_converged").runs, ["cmc"]);
        assert_eq!(
            find("true_mass_kg").runs,
            ["vdc", "pc", "pc-adaptive", "cmc"]
        );
        assert_eq!(find("estimates_on_bounds_final").runs, ["vdc"]);
        // The single arm reports its own metrics, not the dual-arm run's.
        assert_eq!(
            find("internal_force_max_n").runs,
            ["pc", "pc-adaptive", "cmc"]
        );
        assert_eq!(
            find("arm_clearance_min_m").runs,
            ["pc", "pc-adaptive", "cmc"]
        );
        let mut keys: Vec<_> = m.iter().map(|l| l.spec.key).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(
            keys.len(),
            m.len(),
            "a metric key declared twice, differently"
        );
        let c = channels();
        let find = |k: &str| -> Vec<_> { c.iter().filter(|l| l.spec.name == k).collect() };
        // The shared channels: one declaration for every run, or one per number of arms.
        for name in ["time", "position_error", "orientation_error_deg"] {
            assert_eq!(find(name).len(), 1, "{name}");
            assert_eq!(find(name)[0].runs, ["vdc", "pc", "pc-adaptive", "cmc"]);
        }
        let r = find("reference_residual");
        assert_eq!((r[0].spec.shape, r[1].spec.shape), (&[][..], &[2][..]));
        assert_eq!(find("support_gap")[0].runs, ["pc", "pc-adaptive", "cmc"]);
        assert!(find("object_twist")[0].runs.iter().all(|r| *r != "vdc"));
        assert_eq!(find("mass_estimate")[0].runs, ["cmc"]);
        assert_eq!(find("true_grasp_wrenches")[0].spec.shape, [2, 6]);
        // One arm's pressures and both arms' are two declarations of one name.
        let p = find("pressures");
        assert_eq!(p.len(), 2);
        assert_eq!(
            (p[0].spec.shape, &p[0].runs[..]),
            (&[7, 2][..], &["vdc"][..])
        );
        assert_eq!(
            (p[1].spec.shape, &p[1].runs[..]),
            (&[2, 7, 2][..], &["pc", "pc-adaptive", "cmc"][..])
        );
        // Every run's monitor flags its joints: the single arm's and both arms'.
        let f = find("sensor_flags");
        assert_eq!((f[0].spec.shape, &f[0].runs[..]), (&[7][..], &["vdc"][..]));
        assert_eq!(f[1].spec.shape, [2, 7]);
    }
}
