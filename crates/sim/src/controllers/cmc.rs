//! Compliance motion control (`cmc`), the paper's method (`dualarm_vdc_core::cmc`). Logs the
//! object's estimated parameters θ̂_O and scores the mass estimate against the truth.

use super::{Controller, ControllerEntry, ControllerSetup, RunFacts, Runs};
use crate::log::{Channel, Log};
use crate::metrics::{MetricValue, Metrics};
use crate::snapshot::{
    StateVisitor, visit_arm_controller, visit_arm_controller_bits, visit_object_controller,
    visit_object_controller_bits,
};
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64};
use dualarm_vdc_core::cmc::Cmc;
use dualarm_vdc_core::cmc::CmcState;
use dualarm_vdc_core::dual_arm::DualArmController;
use dualarm_vdc_core::nominal::GainsError;

/// The registry's line.
pub const ENTRY: ControllerEntry = ControllerEntry {
    name: "cmc",
    description: "compliance motion control of the object over both arms' VDC, with internal-force control and object adaptation",
    channels: CHANNELS,
    metrics: &[
        &MASS_FINAL,
        &MASS_MEAN_LAST_2S,
        &MASS_ERROR,
        &MASS_CONVERGED,
    ],
    check_table: super::no_own_table,
    runs: Runs::DualArm(build),
};

crate::log::declare_channels! {
    object_estimates: "object_estimates", [13], "kg, kg·m, kg·m²", "θ̂_O: the object's 13 inertial parameters in {O} (docs/theory.md §1.4 order)";
    mass_estimate: "mass_estimate", [], "kg", "m̂_O, the first of θ̂_O";
}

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

#[derive(Clone)]
struct CmcRun {
    cmc: Cmc,
    /// The mass estimate at the last tick observed (kg).
    final_mass: f64,
    /// Sum and count of the mass estimates over the run's last 2 s, and their largest relative
    /// error.
    last_2s: (f64, usize),
    worst_last_2s: f64,
}

/// Both arms' states, then the object controller's.
fn visit_cmc(v: &mut dyn StateVisitor, s: &mut CmcState) {
    for (i, arm) in s.arms.iter_mut().enumerate() {
        visit_arm_controller(v, i + 1, arm);
    }
    visit_object_controller(v, &mut s.object);
}

fn build(s: &ControllerSetup<'_>) -> Result<Box<dyn Controller>, GainsError> {
    Ok(Box::new(CmcRun {
        cmc: Cmc::new(s.arms, s.grasp, s.gains, s.dt, &s.first)?,
        final_mass: f64::NAN,
        last_2s: (0.0, 0),
        worst_last_2s: 0.0,
    }))
}

impl Controller for CmcRun {
    fn control(&mut self) -> &mut dyn DualArmController {
        &mut self.cmc
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }

    fn states(&self, v: &mut dyn StateVisitor) {
        // Visited on a copy: the visit takes the states mutably, and the state is plain data.
        let mut s = self.cmc.state;
        visit_cmc(v, &mut s);
    }

    fn set_states(&mut self, v: &mut dyn StateVisitor) {
        visit_cmc(v, &mut self.cmc.state);
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        let s = &mut self.cmc.state;
        for (i, arm) in s.arms.iter_mut().enumerate() {
            visit_arm_controller_bits(v, i + 1, arm);
        }
        visit_object_controller_bits(v, &mut s.object);
        visit_f64(v, &|| "final_mass".into(), &mut self.final_mass);
        visit_f64(v, &|| "last_2s.sum".into(), &mut self.last_2s.0);
        visit_count(v, &|| "last_2s.ticks".into(), &mut self.last_2s.1);
        visit_f64(v, &|| "worst_last_2s".into(), &mut self.worst_last_2s);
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
        let channels = Channels::of(channels);
        let estimate = &self.cmc.state.object.estimate;
        log.push(channels.object_estimates, estimate.as_slice());
        log.push(channels.mass_estimate, &[estimate[0]]);
    }

    fn observe(&mut self, channels: &[Channel], log: &Log, t: f64, run: &RunFacts) {
        let mass = log.pending(Channels::of(channels).mass_estimate)[0];
        self.final_mass = mass;
        if t >= run.duration - 2.0 {
            self.last_2s = (self.last_2s.0 + mass, self.last_2s.1 + 1);
            let m = run.object_mass;
            // A NaN estimate counts as the worst error, so that it can never read as converged.
            let e = (mass - m).abs() / m;
            if e.is_nan() || e > self.worst_last_2s {
                self.worst_last_2s = e;
            }
        }
    }

    fn metrics(&self, run: &RunFacts, out: &mut Metrics) {
        let m = run.object_mass;
        out.number(&MASS_FINAL, self.final_mass);
        out.set(
            &MASS_MEAN_LAST_2S,
            match self.last_2s {
                (_, 0) => MetricValue::Missing,
                (sum, n) => MetricValue::Number(sum / n as f64),
            },
        );
        out.number(&MASS_ERROR, 100.0 * (self.final_mass - m) / m);
        out.set(
            &MASS_CONVERGED,
            MetricValue::Flag(run.finished && self.worst_last_2s <= 0.015),
        );
    }
}
