//! Each valve checked against the chambers it fills (docs/theory.md §2.7). The actuator law rests
//! on one relation (§2.2): the pressure force's rate, the motion's flows and the leak that the
//! chambers show, Y_d(ḟ_p) θ_d, equal the flows the valve's opening passes, Y_v(u) θ_v. Both sides
//! are computed from readings (strokes, chamber and supply pressures) and the controller's own
//! estimates θ̂_d, θ̂_v, the valve side at the command the valve was given the period before:
//!
//! ```text
//! n = Y_d(x, ẋ, p_a, p_b, ḟ_p) θ̂_d     what the chambers took        (ẋ, ḟ_p filtered derivatives)
//! d = H[Y_v(x, p_a, p_b, u_v) θ̂_v]     what the model says the valve passed (H: the same low-pass)
//! k̂ = ⟨n d⟩ / ⟨d²⟩                      the valve's flow over its model (⟨·⟩: a first-order average)
//! ```
//!
//! with u_v the spool's position half-way through the period, from the valve model's spool driven
//! by the commands (its 30 Hz lag alone would otherwise read as a flow error at every fast change
//! of the command). A worn, clogged or partly blocked valve passes less than its model at every
//! opening, and k̂ falls below one by as much, whatever the motion. While the valve opens far
//! enough for the ratio to be read (⟨d²⟩ above [`ValveCheckSettings::excitation`] of the full
//! opening's flow, squared) and both chambers have lain clear of cavitation and relief for three
//! of the averages' time constants (where the plant's flows leave the relation), a k̂ below one by more than [`ValveCheckSettings::threshold`] for
//! [`ValveCheckSettings::ticks`] periods in a row rescales θ̂_v by k̂: the inverse valve map asks
//! for the opening the valve needs now, where the gradient law of θ̂_v (§2.2) would take seconds to
//! learn it. The averages are rescaled with θ̂_v, so that the ratio reads one again at once. The
//! valve is flagged while the product of its rescalings is below one by more than half the
//! threshold; a flagged valve is followed closely (rescaled whenever k̂ is off one by more than a
//! quarter of the threshold, that long), up to where it started, so that one that recovers is
//! handed back to its model. While flagged, the actuator's estimates are the check's alone: the
//! period's gradient updates of θ̂_f, θ̂_d and θ̂_v are undone, since their signal is the force
//! error the loss makes, and what they learnt from it would outlast the valve's recovery. Only a
//! loss is checked for: in a fast change of the commands (the velocity step of `paper`) the ratio
//! reads up to 1.3, where the model's orifice and the chambers' compressibility part ways, and more
//! flow than modelled is what the gradient law learns anyway.

use crate::filters::{Biquad, FirstOrder};
use crate::hydraulic_control::{ActuatorEstimates, ActuatorGeometry};
use dualarm_hydraulics::orifice::nu;
use dualarm_hydraulics::valve::SpoolState;
use dualarm_hydraulics::{Actuator, SpoolMotion};

/// Thresholds of the valve check (the scenario's `[monitor]` table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValveCheckSettings {
    /// Largest loss 1 − k̂ of a valve that agrees with its model.
    pub threshold: f64,
    /// Periods in a row k̂ must stay beyond the threshold.
    pub ticks: u32,
    /// The smallest RMS model flow the ratio is read at, as a fraction of the full opening's.
    pub excitation: f64,
    /// Cut-off (Hz) of the filtered derivatives ẋ, ḟ_p and of the model flow's low-pass H.
    pub cutoff_hz: f64,
    /// Time constant (s) of the averages ⟨·⟩.
    pub averaging: f64,
}

/// What the check knows of one valve: the controller's geometry, the spool's motion, and the
/// pressures between which its chambers obey the relation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValveModel {
    /// The actuator's geometry as the controller knows it.
    pub geometry: ActuatorGeometry,
    /// The spool's exact motion over a period of a held command.
    pub spool: SpoolMotion,
    /// The chamber pressures (Pa) between which the ratio is read: a twentieth of the supply
    /// clear of cavitation and of the relief valve's setting.
    pub pressures: (f64, f64),
    /// The sampling period (s).
    pub period: f64,
}

impl ValveModel {
    /// The model of actuator `a`'s valve, sampled every `dt`.
    pub fn of(a: &Actuator, dt: f64) -> Self {
        let margin = 0.05 * a.supply.supply_pressure;
        Self {
            geometry: ActuatorGeometry::of(a),
            spool: SpoolMotion::new(&a.valve, dt),
            pressures: (
                a.chambers.fluid.cavitation_pressure + margin,
                a.chambers.relief.pressure - margin,
            ),
            period: dt,
        }
    }
}

/// What the check remembers of one valve between periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValveWatch {
    /// ḟ_p from the chamber pressures read.
    pub force_rate: Biquad,
    /// ẋ from the strokes read.
    pub stroke_rate: Biquad,
    /// H of the model flow.
    pub model_flow: Biquad,
    /// ⟨n d⟩.
    pub product: FirstOrder,
    /// ⟨d²⟩.
    pub energy: FirstOrder,
    /// The command the valve was given the period before, `None` before the first.
    pub command: Option<f64>,
    /// The model's spool at this period's start.
    pub spool: SpoolState,
    /// Periods in a row k̂ has been beyond the threshold.
    pub beyond: u32,
    /// Periods in a row both chambers have been clear of cavitation and relief.
    pub clear: u32,
    /// The last k̂ read (1 before the first).
    pub ratio: f64,
    /// The product of the rescalings so far.
    pub scale: f64,
    /// The actuator's estimates as the check left them, while the valve is flagged.
    pub held: Option<ActuatorEstimates>,
}

impl ValveWatch {
    /// A watch sampled every `dt`.
    pub fn new(settings: &ValveCheckSettings, dt: f64) -> Self {
        let rate = Biquad::derivative(settings.cutoff_hz, 1.0, dt);
        let average = FirstOrder::new(1.0 / settings.averaging, dt);
        Self {
            force_rate: rate,
            stroke_rate: rate,
            model_flow: Biquad::low_pass(settings.cutoff_hz, 1.0, dt),
            product: average,
            energy: average,
            command: None,
            spool: SpoolState::default(),
            beyond: 0,
            clear: 0,
            ratio: 1.0,
            scale: 1.0,
            held: None,
        }
    }

    /// A period not read (its chamber pressures replaced): the model's spool still follows
    /// `command`, the ratio waits for readings again.
    pub fn pass(&mut self, v: &ValveModel, command: f64) {
        if let Some(given) = self.command.replace(command) {
            self.spool = v.spool.path(&self.spool, given).end;
        }
        self.beyond = 0;
    }

    /// Whether the valve is flagged: its rescalings, together, below one by more than half the
    /// threshold.
    pub fn flagged(&self, settings: &ValveCheckSettings) -> bool {
        self.scale < 1.0 - 0.5 * settings.threshold
    }
}

/// What [`check`] found this period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValveCheck {
    /// The ratio could not be read: the valve nearly closed.
    Unread,
    /// k̂, within the threshold or not yet for long enough.
    Read(f64),
    /// θ̂_v was rescaled by this k̂.
    Rescaled(f64),
}

/// One period of the check of valve `v` (its supply replaced by the reading `supply`): stroke
/// `x`, chamber pressures `pa`, `pb` as read, the controller's estimates `est` after its tick,
/// which gave the valve `command`. Rescales `est.valve` when k̂ has been off one for long enough,
/// and holds it where the check left it while the valve is flagged.
pub fn check(
    settings: &ValveCheckSettings,
    w: &mut ValveWatch,
    v: &ValveModel,
    reading: (f64, f64, f64, f64),
    est: &mut ActuatorEstimates,
    command: f64,
) -> ValveCheck {
    if let Some(held) = w.held {
        *est = held;
    }
    let found = read(settings, w, v, reading, est, command);
    w.held = w.flagged(settings).then_some(*est);
    found
}

/// [`check`] without the hold: reads k̂ and rescales.
fn read(
    settings: &ValveCheckSettings,
    w: &mut ValveWatch,
    v: &ValveModel,
    (x, pa, pb, supply): (f64, f64, f64, f64),
    est: &mut ActuatorEstimates,
    command: f64,
) -> ValveCheck {
    let g = v.geometry.with_supply(supply);
    let force_rate = w.force_rate.step(g.area_a * pa - g.area_b * pb);
    let xdot = w.stroke_rate.step(x);
    let taken = g
        .cylinder_regressor(x, xdot, pa, pb, force_rate)
        .dot(&est.cylinder);
    let Some(given) = w.command.replace(command) else {
        return ValveCheck::Unread;
    };
    let path = v.spool.path(&w.spool, given);
    w.spool = path.end;
    let opening = path.middle.position.clamp(-1.0, 1.0);
    let passed = w
        .model_flow
        .step(g.valve_regressor(x, pa, pb, opening).dot(&est.valve));
    let product = w.product.step(taken * passed);
    let energy = w.energy.step(passed * passed);
    // The flow into chamber A at full opening from an empty chamber: the scale of the valve.
    let full = nu(g.supply_pressure - g.return_pressure, g.transition_pressure) / g.heights(x).0
        * est.valve[0];
    let (low, high) = v.pressures;
    w.clear = if [pa, pb].iter().all(|&p| p > low && p < high) {
        w.clear.saturating_add(1)
    } else {
        0
    };
    // The averages remember about three time constants: read them once that long is clear.
    let settled = f64::from(w.clear) * v.period >= 3.0 * settings.averaging;
    if !(settled && energy > (settings.excitation * full).powi(2)) {
        w.beyond = 0;
        return ValveCheck::Unread;
    }
    let read = product / energy;
    w.ratio = read;
    let beyond = if w.flagged(settings) {
        (read - 1.0).abs() > 0.25 * settings.threshold
    } else {
        read < 1.0 - settings.threshold
    };
    w.beyond = if beyond { w.beyond + 1 } else { 0 };
    if w.beyond < settings.ticks || !read.is_finite() || read <= 0.0 {
        return ValveCheck::Read(read);
    }
    let k = read.min(1.0 / w.scale);
    est.valve *= k;
    for z in w.model_flow.state_mut() {
        *z *= k;
    }
    w.product.scale(k);
    w.energy.scale(k * k);
    w.scale *= k;
    w.beyond = 0;
    w.ratio = 1.0;
    ValveCheck::Rescaled(k)
}
