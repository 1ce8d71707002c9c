//! Compliance motion control (`cmc`), the paper's method (`dualarm_vdc_core::cmc`). Logs the
//! object's estimated parameters θ̂_O and scores the mass estimate against the truth.

use super::{Controller, ControllerSetup, Entry, RunFacts};
use crate::log::{Channel, ChannelSpec, Log};
use crate::metrics::{MetricValue, Metrics};
use dualarm_vdc_core::cmc::Cmc;
use dualarm_vdc_core::dual_arm::DualArmController;
use dualarm_vdc_core::nominal::GainsError;

/// The registry's line.
pub const ENTRY: Entry = Entry {
    name: "cmc",
    description: "compliance motion control of the object over both arms' VDC, with internal-force control and object adaptation",
    channels: &[&OBJECT_ESTIMATES, &MASS_ESTIMATE],
    metrics: &[
        &MASS_FINAL,
        &MASS_MEAN_LAST_2S,
        &MASS_ERROR,
        &MASS_CONVERGED,
    ],
    check_table: super::no_own_table,
    build,
};

const OBJECT_ESTIMATES: ChannelSpec = ChannelSpec {
    name: "object_estimates",
    shape: &[13],
    unit: "kg, kg·m, kg·m²",
    description: "θ̂_O: the object's 13 inertial parameters in {O} (docs/theory.md §1.4 order)",
};
const MASS_ESTIMATE: ChannelSpec = ChannelSpec {
    name: "mass_estimate",
    shape: &[1],
    unit: "kg",
    description: "m̂_O, the first of θ̂_O",
};

crate::metrics::declare_metric!(
    MASS_FINAL,
    "mass_estimate_final_kg",
    "kg",
    "m̂_O at the end of the run."
);
crate::metrics::declare_metric!(
    MASS_MEAN_LAST_2S,
    "mass_estimate_mean_last2s_kg",
    "kg",
    "Mean of m̂_O over the scenario's last 2 s."
);
crate::metrics::declare_metric!(
    MASS_ERROR,
    "mass_estimate_error_pct",
    "%",
    "(m̂_O at the end − m) / m, in percent, m the object's true mass."
);
crate::metrics::declare_metric!(
    MASS_CONVERGED,
    "mass_converged",
    "1",
    "Whether the run finished with |m̂_O − m| / m ≤ 1.5 % at every tick of its last 2 s."
);

struct CmcRun {
    cmc: Cmc,
}

fn build(s: &ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError> {
    Ok(Box::new(CmcRun {
        cmc: Cmc::new(s.arms, s.grasp, s.gains, s.dt, &s.first)?,
    }))
}

impl Controller for CmcRun {
    fn control(&mut self) -> &mut dyn DualArmController {
        &mut self.cmc
    }

    fn warnings(&self) -> Vec<String> {
        let a = &self.cmc.controller.object.adaptation;
        let m = self.cmc.state.object.estimate[0];
        let side = if m <= a.lower[0] {
            "lower"
        } else if m >= a.upper[0] {
            "upper"
        } else {
            return Vec::new();
        };
        vec![format!(
            "the object's mass estimate ended on its {side} bound ({m:.2} kg, bounds {:.2}–{:.2} kg): \
             the truth may lie outside controller.object.adaptation_bounds × the initial guess",
            a.lower[0], a.upper[0]
        )]
    }

    fn log(&self, channels: &[Channel], log: &mut Log) {
        let estimate = &self.cmc.state.object.estimate;
        log.push(channels[0], estimate.as_slice());
        log.push(channels[1], &[estimate[0]]);
    }

    fn metrics(&self, channels: &[Channel], log: &Log, run: &RunFacts, out: &mut Metrics) {
        let mass = log.series(channels[1]);
        let last: Vec<f64> = log
            .series(run.time)
            .iter()
            .zip(mass)
            .filter(|(t, _)| **t >= run.duration - 2.0)
            .map(|(_, m)| *m)
            .collect();
        let m = run.object_mass;
        let final_mass = mass[mass.len() - 1];
        out.number(&MASS_FINAL, final_mass);
        out.set(
            &MASS_MEAN_LAST_2S,
            if last.is_empty() {
                MetricValue::Missing
            } else {
                MetricValue::Number(last.iter().sum::<f64>() / last.len() as f64)
            },
        );
        out.number(&MASS_ERROR, 100.0 * (final_mass - m) / m);
        out.set(
            &MASS_CONVERGED,
            MetricValue::Flag(run.finished && last.iter().all(|x| (x - m).abs() / m <= 0.015)),
        );
    }
}
