//! The wrist-sensor estimator of the held object's inertial parameters (docs/theory.md §5.8): the
//! object's own equation of motion, measured, beside VDC's tracking-error adaptation.
//!
//! The wrist sensors measure what the arms apply to the object; moved to {O} and summed they are
//! the net wrench ^O F, and the object's Newton–Euler equation is linear in θ_O:
//!
//! ```text
//! Y(V, V̇, ω, g) θ_O = ^O F,      Y(V, V̇, ω, g) = Y(0, V̇, 0, 0) + Y(V, 0, ω, g)
//! ```
//!
//! with V the object's twist from the measured joint angles through the arms' kinematics (no
//! acceleration is measured). Both sides pass through the low-pass H = a/(s + a). The first term
//! is linear in V̇ with constant coefficients ({O} is the body's own frame), so its filtered value
//! is `Y(0, a (V − H[V]), 0, 0)`: the filtered regressor
//!
//! ```text
//! Y_f = Y(0, a (V − H[V]), 0, 0) + H[Y(V, 0, ω, g)],      F_f = H[^O F]
//! ```
//!
//! needs V alone. Its prediction error ε = Y_f θ̂_O − F_f enters the adaptation signal as
//! −γ Y_fᵀ ε beside VDC's Yᵀ(V_r − V): a composite law. At rest Y_f is the gravity regressor, so the
//! static wrenches weigh the object and the static moments place its centre of mass across
//! gravity; the path's motion reveals the rest, as far as it excites it.
//!
//! The filters are discretised exactly for an input held over each period, and start at their
//! first input (so the first tick's ε compares the unfiltered equation, V̇ = 0).

use dualarm_model::regressor::{Parameters, Regressor, regressor, regressor_times};
use dualarm_model::spatial::{Twist, Wrench};
use nalgebra::Vector3;

/// The estimator's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristEstimator {
    /// a of H = a/(s + a) (1/s).
    pub filter_rate: f64,
    /// γ: the prediction error's weight in the adaptation signal, (m/s)/N: it turns a wrench
    /// error into the tracking signal's velocity error (docs/theory.md §5.8).
    pub gain: f64,
    /// The control period (s).
    pub dt: f64,
}

/// What the estimator remembers between ticks: its filters' outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristEstimatorState {
    /// `H[V]`, {O} axes.
    pub twist: Twist,
    /// `H[Y(V, 0, ω, g)]`.
    pub regressor: Regressor,
    /// `H[^O F]`, {O} axes.
    pub wrench: Wrench,
    started: bool,
}

/// One tick's filtered equation and its error, for the log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristTick {
    /// ε = Y_f θ̂_O − F_f: what the estimate's filtered equation misses (N, N·m).
    pub prediction_error: Wrench,
    /// −γ Y_fᵀ ε: the signal the estimator adds to the adaptation's.
    pub signal: Parameters,
}

impl WristEstimatorState {
    /// Whether the filters have taken their first input: with their outputs, what a saved run's
    /// estimator must get back.
    pub fn started_mut(&mut self) -> &mut bool {
        &mut self.started
    }
}

impl WristEstimator {
    /// The state before the first tick.
    pub fn start(&self) -> WristEstimatorState {
        WristEstimatorState {
            twist: Twist::zeros(),
            regressor: Regressor::zeros(),
            wrench: Wrench::zeros(),
            started: false,
        }
    }

    /// One period: the object's measured twist `twist` (its angular part ω), gravity up in {O}
    /// `g_up`, the measured net wrench `net` ({O} axes) and the estimate θ̂_O in; the signal out.
    pub fn step(
        &self,
        state: &mut WristEstimatorState,
        twist: &Twist,
        g_up: &Vector3<f64>,
        net: &Wrench,
        estimate: &Parameters,
    ) -> WristTick {
        let omega = twist.fixed_rows::<3>(3).into_owned();
        let slow = regressor(twist, &Twist::zeros(), &omega, g_up);
        if state.started {
            let alpha = 1.0 - (-self.filter_rate * self.dt).exp();
            state.twist += (twist - state.twist) * alpha;
            state.regressor += (slow - state.regressor) * alpha;
            state.wrench += (net - state.wrench) * alpha;
        } else {
            state.twist = *twist;
            state.regressor = slow;
            state.wrench = *net;
            state.started = true;
        }
        let rate = (twist - state.twist) * self.filter_rate;
        let filtered = regressor(&Twist::zeros(), &rate, &Vector3::zeros(), &Vector3::zeros())
            + state.regressor;
        let prediction_error = regressor_times(&filtered, estimate) - state.wrench;
        WristTick {
            prediction_error,
            signal: -(filtered.tr_mul(&prediction_error)) * self.gain,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualarm_model::regressor::regressor_times;
    use nalgebra::Vector6;

    /// A body's θ: 200 kg, its centre of mass off {O}, a full inertia (the 13 entries of
    /// `dualarm_model::regressor`).
    fn theta() -> Parameters {
        let (m, r) = (200.0, Vector3::new(0.03, -0.02, 0.01));
        let mut t = Parameters::zeros();
        t[0] = m;
        t.fixed_rows_mut::<3>(1).copy_from(&(r * m));
        t.fixed_rows_mut::<3>(4)
            .copy_from(&r.component_mul(&r).scale(m));
        t[7] = m * r.x * r.y - 0.4;
        t[8] = m * r.x * r.z + 0.2;
        t[9] = m * r.y * r.z - 0.1;
        t[10] = 6.0;
        t[11] = 20.0;
        t[12] = 24.0;
        t
    }

    /// A smooth twist, its rate and a turning gravity at time t (any smooth signals do: the
    /// filtered equation is an identity of the regressor's linearity).
    fn motion(t: f64) -> (Twist, Twist, Vector3<f64>) {
        let w = [1.3, 0.7, 2.1, 0.9, 1.7, 0.5];
        let v = Vector6::from_fn(|k, _| 0.2 * (w[k] * t + k as f64).sin());
        let dv = Vector6::from_fn(|k, _| 0.2 * w[k] * (w[k] * t + k as f64).cos());
        let g = Vector3::new(0.3 * (0.4 * t).sin(), 0.2 * (0.3 * t).cos(), 9.8);
        (v, dv, g)
    }

    fn run(estimate: &Parameters, ticks: usize) -> Vec<(WristTick, Wrench)> {
        let e = WristEstimator {
            filter_rate: 10.0,
            gain: 1e-3,
            dt: 1e-3,
        };
        let mut s = e.start();
        (0..ticks)
            .map(|k| {
                let (v, dv, g) = motion(k as f64 * e.dt);
                let omega = v.fixed_rows::<3>(3).into_owned();
                let f = regressor_times(&regressor(&v, &dv, &omega, &g), &theta());
                (e.step(&mut s, &v, &g, &f, estimate), f)
            })
            .collect()
    }

    #[test]
    fn the_true_parameters_satisfy_the_filtered_equation() {
        // Once the start's transient has decayed (the filters start at rest, the signals do not;
        // e^(−a t) over 1 s), the filters' discretisation leaves an error of the order of the
        // period times the signals' frequency: 2.4e-4 measured.
        let worst = run(&theta(), 3000)
            .iter()
            .skip(1000)
            .map(|(tick, f)| tick.prediction_error.norm() / f.norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "{worst}");
    }

    #[test]
    fn the_signal_descends_on_the_estimate_error() {
        let truth = theta();
        let mut wrong = truth;
        wrong[0] *= 0.8;
        wrong[2] += 3.0;
        wrong[11] *= 1.5;
        for (tick, _) in run(&wrong, 3000).iter().skip(1) {
            // −γ Y_fᵀ Y_f (θ̂ − θ) up to the discretisation: against θ̂ − θ.
            assert!(tick.signal.dot(&(wrong - truth)) < 0.0);
        }
    }
}
