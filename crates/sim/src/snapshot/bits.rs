//! A snapshot as exact bits, to save a run and continue it later in another process: the
//! vector's continuous states and everything else a [`Snapshot`] holds that the scenario does not
//! give (the filters' starts, the IK's residual, the noise generators, the parameters faults
//! changed and the faults' memory, the time and counts, the metric accumulators, the watch, the
//! clearance watch, the log's counts), each a named 64-bit word ([`dualarm_model::bits`]).
//!
//! [`Snapshot::bits`] reads them; [`Snapshot::with_bits`] writes them into a snapshot of a run
//! built anew from the same scenario and controller, which the run then restores
//! ([`crate::closed_loop::ClosedLoop::restore`]): it continues bit for bit as the saved run
//! would have, its log holding no row, its counts at the saved tick (as a streamed log's). The
//! names are checked entry by entry: words of another scenario's run, controller or layout are
//! refused. An engine whose state cannot be saved (rapier) is refused, naming `plant.engine`.

use super::{Snapshot, SnapshotError, StateVisitor, visit_arm_controller};
use crate::closed_loop::RunRecord;
use dualarm_model::DOF;
use dualarm_model::bits::{BitsVisitor, visit_count, visit_f64, visit_f64s, visit_flag};
use dualarm_vdc_core::arm_controller::ArmControllerState;
use dualarm_vdc_core::object_controller::ObjectControllerState;

/// The continuous states' visit ([`StateVisitor`]) seen as words.
pub(crate) struct Continuous<'a>(pub(crate) &'a mut dyn BitsVisitor);

impl StateVisitor for Continuous<'_> {
    fn state(&mut self, name: &dyn Fn() -> String, value: &mut f64) {
        visit_f64(self.0, name, value);
    }
}

/// Prefixes the names of another visitor's words with `prefix` and a dot.
pub(crate) struct PrefixedBits<'a> {
    pub(crate) prefix: &'a str,
    pub(crate) inner: &'a mut dyn BitsVisitor,
}

impl BitsVisitor for PrefixedBits<'_> {
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64) {
        let prefix = self.prefix;
        self.inner.word(&|| format!("{prefix}.{}", name()), word);
    }
}

/// Visits one arm controller's state (`arm` from 1): the continuous states of
/// [`visit_arm_controller`], then the start posture, the IK's residual and whether each filter
/// has started.
pub(crate) fn visit_arm_controller_bits(
    v: &mut dyn BitsVisitor,
    arm: usize,
    s: &mut ArmControllerState,
) {
    visit_arm_controller(&mut Continuous(v), arm, s);
    visit_f64s(v, &|| format!("arm{arm}.posture"), s.posture.as_mut_slice());
    visit_f64(
        v,
        &|| format!("arm{arm}.ik_residual"),
        &mut s.reference.residual,
    );
    for j in 0..DOF {
        let n = j + 1;
        let started = |filter: &'static str| move || format!("arm{arm}.J{n}.{filter}.started");
        let a = &mut s.actuators[j];
        visit_flag(v, &started("force_rate_filter"), a.force_rate.started_mut());
        visit_flag(v, &started("rate_filter"), s.joint_rate[j].started_mut());
        visit_flag(
            v,
            &started("stroke_rate_filter"),
            s.stroke_rate[j].started_mut(),
        );
        let [pa, pb] = &mut s.pressure[j];
        visit_flag(v, &started("p_a_filter"), pa.started_mut());
        visit_flag(v, &started("p_b_filter"), pb.started_mut());
    }
    for (b, filter) in s.required_rate.iter_mut().enumerate() {
        let n = b + 1;
        visit_flag(
            v,
            &|| format!("arm{arm}.B{n}.required_rate_filter.started"),
            filter.started_mut(),
        );
    }
}

/// Visits the object controller's state: its continuous states, then whether its filters have
/// started.
pub(crate) fn visit_object_controller_bits(v: &mut dyn BitsVisitor, s: &mut ObjectControllerState) {
    super::visit_object_controller(&mut Continuous(v), s);
    visit_flag(v, &|| "started".into(), s.started_mut());
    visit_flag(
        v,
        &|| "rate_filter.started".into(),
        s.rate_filter.started_mut(),
    );
    if let Some(w) = &mut s.wrist {
        visit_flag(v, &|| "wrist.started".into(), w.started_mut());
    }
}

/// Visits a run's bookkeeping: the log's counts (it holds no row in a snapshot) and the wall
/// time spent, which counts on in the continued run. A failed run has nothing to continue.
pub(crate) fn visit_record(
    v: &mut dyn BitsVisitor,
    r: &mut RunRecord,
) -> Result<(), SnapshotError> {
    if let Some(e) = &r.error {
        return Err(SnapshotError::Bits(format!(
            "the run stopped at t = {:.3} s ({}): nothing to continue",
            e.time, e.reason
        )));
    }
    let (mut ticks, mut kept) = (r.log.ticks(), r.log.rows_kept_total());
    visit_count(v, &|| "log.ticks".into(), &mut ticks);
    visit_count(v, &|| "log.rows".into(), &mut kept);
    r.log.set_counts(ticks, kept);
    visit_f64(v, &|| "wall_s".into(), &mut r.wall_s);
    Ok(())
}

/// Reads every word, with its name.
#[derive(Default)]
struct Reader {
    names: Vec<String>,
    words: Vec<u64>,
}

impl BitsVisitor for Reader {
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64) {
        self.names.push(name());
        self.words.push(*word);
    }
}

/// Writes saved words in order, each only where its name is the one saved (`names` and
/// `words` of one length).
struct Loader<'a> {
    names: &'a [String],
    words: &'a [u64],
    at: usize,
    mismatch: Option<String>,
}

impl BitsVisitor for Loader<'_> {
    fn word(&mut self, name: &dyn Fn() -> String, word: &mut u64) {
        if self.mismatch.is_some() {
            return;
        }
        let at = self.at;
        self.at += 1;
        match self.names.get(at) {
            Some(saved) if *saved == name() => *word = self.words[at],
            Some(saved) => {
                self.mismatch = Some(format!(
                    "entry {at} is {saved:?}, where this run has {:?}",
                    name()
                ))
            }
            None => {
                self.mismatch = Some(format!(
                    "{} entries, where this run has more ({:?} is missing)",
                    self.names.len(),
                    name()
                ))
            }
        }
    }
}

impl Snapshot {
    /// Every value the snapshot holds that its run's scenario does not give, as named exact
    /// bits (see [`crate::snapshot::bits`]). An error for a run over an engine whose state cannot be
    /// saved, or one that stopped on a failure.
    pub fn bits(&self) -> Result<(Vec<String>, Vec<u64>), SnapshotError> {
        let mut run = self.run.duplicate();
        let mut reader = Reader::default();
        run.visit_bits(&mut reader)?;
        Ok((reader.names, reader.words))
    }

    /// This snapshot (of a run built anew from a scenario) with the `words` that
    /// [`Snapshot::bits`] gave for a run of the same scenario and controller, `names` theirs:
    /// restored, the run continues as that one. An error, naming the first entry that differs,
    /// for words of another run, and for a state the plant refuses.
    pub fn with_bits(&self, names: &[String], words: &[u64]) -> Result<Snapshot, SnapshotError> {
        if names.len() != words.len() {
            return Err(SnapshotError::Bits(format!(
                "{} names for {} words",
                names.len(),
                words.len()
            )));
        }
        let mut run = self.run.duplicate();
        let mut loader = Loader {
            names,
            words,
            at: 0,
            mismatch: None,
        };
        let refreshed = run.visit_bits(&mut loader);
        if let Some(m) = loader.mismatch {
            return Err(SnapshotError::Bits(format!("not of this run: {m}")));
        }
        refreshed?;
        if loader.at != names.len() {
            return Err(SnapshotError::Bits(format!(
                "not of this run: {} entries, where this run has {}",
                names.len(),
                loader.at
            )));
        }
        Ok(Snapshot::new(run))
    }
}
