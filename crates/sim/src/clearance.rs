//! The clearance between the arms, the object and the supports along a run: each link a capsule
//! of the scenario's radius (`arm.link_radii`), checked every [`CLEARANCE_EVERY`] ticks by parry's
//! queries (`dualarm_plant_rapier::clearance`), its minima reported as metrics and an overlap of
//! the two arms' shapes as a warning.

use crate::metrics::{MetricSpec, MetricValue, Metrics};
use crate::setup::Setup;
use crate::setup::plant::surroundings;
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64, visit_option};
use dualarm_model::{JointVector, Pose};
use dualarm_plant_rapier::clearance::Clearance;

/// Ticks between two clearance checks (10 ms at 1 kHz): the arms move at most a few millimetres
/// in between.
pub const CLEARANCE_EVERY: usize = 10;

crate::metrics::declare_metric!(
    pub ARM_CLEARANCE_MIN,
    "arm_clearance_min_m",
    "m",
    "Smallest signed distance between a link of arm 1 and one of arm 2 (capsules of arm.link_radii), every 10 ticks; negative while they overlap."
);
crate::metrics::declare_metric!(
    pub OBJECT_CLEARANCE_MIN,
    "arm_object_clearance_min_m",
    "m",
    "Smallest signed distance between an arm's links (the last, which holds it, left out) and the object's box, every 10 ticks."
);
crate::metrics::declare_metric!(
    pub SUPPORT_CLEARANCE_MIN,
    "arm_support_clearance_min_m",
    "m",
    "Smallest signed distance between an arm's links and the supports, every 10 ticks (not defined without supports)."
);

/// The clearance metrics, in the order runs report them.
pub const METRICS: &[&MetricSpec] = &[
    &ARM_CLEARANCE_MIN,
    &OBJECT_CLEARANCE_MIN,
    &SUPPORT_CLEARANCE_MIN,
];

/// The shapes of a set-up's machine: both arms' links with its link radii, the object's box and
/// the supports.
pub fn shapes(setup: &Setup) -> Clearance {
    let model = setup.plant();
    Clearance::new(
        [model.arms[0].model.clone(), model.arms[1].model.clone()],
        [setup.link_radii(); 2],
        &surroundings(setup.scenario()),
    )
}

/// The smallest arm-to-arm clearance so far: where and when.
#[derive(Clone, Copy, Debug, Default)]
struct Pair {
    distance: f64,
    time: f64,
    links: (usize, usize),
}

/// The run's smallest clearances.
#[derive(Clone, Debug)]
pub struct ClearanceWatch {
    shapes: Clearance,
    has_supports: bool,
    ticks: usize,
    arms: Option<Pair>,
    /// The first overlap of the two arms' shapes.
    overlap: Option<Pair>,
    object: f64,
    supports: f64,
}

impl ClearanceWatch {
    /// A watch over the shapes of `setup`'s machine.
    pub fn new(setup: &Setup) -> Self {
        Self {
            shapes: shapes(setup),
            has_supports: !setup.scenario().spec.supports.is_empty(),
            ticks: 0,
            arms: None,
            overlap: None,
            object: f64::INFINITY,
            supports: f64::INFINITY,
        }
    }

    /// Visits the minima so far as exact bits ([`crate::snapshot::Snapshot::bits`]).
    pub fn visit_bits(&mut self, v: &mut dyn BitsVisitor) {
        visit_count(v, &|| "clearance.ticks".into(), &mut self.ticks);
        for (name, slot) in [
            ("clearance.arms", &mut self.arms),
            ("clearance.overlap", &mut self.overlap),
        ] {
            visit_option(v, &|| name.into(), slot, |v, p| {
                visit_f64(v, &|| format!("{name}.distance"), &mut p.distance);
                visit_f64(v, &|| format!("{name}.time"), &mut p.time);
                visit_count(v, &|| format!("{name}.link1"), &mut p.links.0);
                visit_count(v, &|| format!("{name}.link2"), &mut p.links.1);
            });
        }
        visit_f64(v, &|| "clearance.object".into(), &mut self.object);
        visit_f64(v, &|| "clearance.supports".into(), &mut self.supports);
    }

    /// One tick's true joint angles and pose of {O} at `time`.
    pub fn observe(&mut self, time: f64, q: &[JointVector; 2], object: &Pose) {
        self.ticks += 1;
        if !(self.ticks - 1).is_multiple_of(CLEARANCE_EVERY) {
            return;
        }
        let c = self.shapes.at(q, object);
        let pair = Pair {
            distance: c.arms.distance,
            time,
            links: (c.arms.first, c.arms.second),
        };
        if self.arms.is_none_or(|p| pair.distance < p.distance) {
            self.arms = Some(pair);
        }
        if pair.distance < 0.0 && self.overlap.is_none() {
            self.overlap = Some(pair);
        }
        self.object = self
            .object
            .min(c.object[0].distance.min(c.object[1].distance));
        self.supports = self
            .supports
            .min(c.supports[0].distance.min(c.supports[1].distance));
    }

    /// The minima as metrics (missing before the first check, and to the supports without any).
    pub fn write(&self, out: &mut Metrics) {
        let value = |checked: bool, x: f64| {
            if checked {
                MetricValue::Number(x)
            } else {
                MetricValue::Missing
            }
        };
        let checked = self.arms.is_some();
        out.set(
            &ARM_CLEARANCE_MIN,
            value(checked, self.arms.map_or(f64::NAN, |p| p.distance)),
        );
        out.set(&OBJECT_CLEARANCE_MIN, value(checked, self.object));
        out.set(
            &SUPPORT_CLEARANCE_MIN,
            value(checked && self.has_supports, self.supports),
        );
    }

    /// An overlap of the arms' shapes, in one sentence.
    pub fn warning(&self) -> Option<String> {
        self.overlap.map(|p| {
            format!(
                "the arms' shapes overlap: link {} of arm 1 and link {} of arm 2 by {:.1} mm at \
                 t = {:.3} s (capsules of arm.link_radii)",
                p.links.0 + 1,
                p.links.1 + 1,
                -1e3 * p.distance,
                p.time
            )
        })
    }
}

/// The closest approach of the two arms along `q` (per sample, with {O} at `object`): its
/// distance, the links (0-based) and the sample's index; and the smallest arm-to-object and
/// arm-to-support clearances.
pub fn along(
    shapes: &Clearance,
    q: &[[JointVector; 2]],
    object: &[Pose],
) -> ((f64, usize, usize, usize), f64, f64) {
    let mut arms = (f64::INFINITY, 0, 0, 0);
    let (mut to_object, mut to_supports) = (f64::INFINITY, f64::INFINITY);
    for (k, (q, o)) in q.iter().zip(object).enumerate() {
        let c = shapes.at(q, o);
        if c.arms.distance < arms.0 {
            arms = (c.arms.distance, c.arms.first, c.arms.second, k);
        }
        to_object = to_object.min(c.object[0].distance.min(c.object[1].distance));
        to_supports = to_supports.min(c.supports[0].distance.min(c.supports[1].distance));
    }
    (arms, to_object, to_supports)
}
