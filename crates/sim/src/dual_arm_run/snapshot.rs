//! A dual-arm run's snapshot: the run cloned without its log's rows.

use super::DualArmRun;
use crate::snapshot::{
    Frozen, Prefixed, PrefixedBits, Snapshot, SnapshotError, StateVisitor, Writer, restore_run,
    visit_plant_state, visit_record,
};
use dualarm_model::bits::BitsVisitor;
use dualarm_plant::environment::Environment;
use dualarm_plant::error::PlantError;
use dualarm_plant::state::PlantState;
use std::any::Any;

impl<E: Environment + Clone + 'static> DualArmRun<E> {
    /// Every part cloned but the log's rows. Each field is named, so that a field added to the
    /// run is a compile error here until its snapshot is decided.
    fn without_rows(&self) -> Self {
        Self {
            plant: self.plant.clone(),
            control: self.control.boxed_clone(),
            kind: self.kind,
            path: self.path.clone(),
            duration: self.duration,
            grasp_u: self.grasp_u,
            eta_opt_map: self.eta_opt_map,
            object_mass: self.object_mass,
            channels: self.channels,
            controller_channels: self.controller_channels.clone(),
            contact_channels: self.contact_channels,
            clearance: self.clearance.clone(),
            watch: self.watch.clone(),
            window: self.window,
            tracking: self.tracking.clone(),
            wrenches: self.wrenches,
            record: self.record.without_rows(),
            valves: self.valves.clone(),
            agent: self.agent.clone(),
            // Written before it is read in every period: nothing a restored run needs.
            last_tick: self.last_tick,
            monitor: self.monitor.clone(),
        }
    }

    pub(super) fn take_snapshot(&self) -> Snapshot {
        Snapshot::new(Box::new(self.without_rows()))
    }

    pub(super) fn restore_snapshot(&mut self, snapshot: &Snapshot) -> Result<(), SnapshotError> {
        restore_run(
            self,
            snapshot,
            "a snapshot of another kind of run (single-arm, or over another engine type)",
            Self::without_rows,
        )
    }
}

impl<E: Environment + Clone + 'static> Frozen for DualArmRun<E> {
    fn duplicate(&self) -> Box<dyn Frozen> {
        Box::new(self.without_rows())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn states(&self, v: &mut dyn StateVisitor) {
        visit_plant_state(v, &mut self.plant.truth().state());
        self.control.states(&mut Prefixed {
            prefix: self.kind,
            inner: v,
        });
    }

    fn set_states(&mut self, w: &mut Writer<'_>) -> Result<(), PlantError> {
        let mut state = self.plant.truth().state();
        visit_plant_state(w, &mut state);
        if w.changed() > 0 {
            self.plant.replace_state(&state)?;
        }
        self.control.set_states(&mut Prefixed {
            prefix: self.kind,
            inner: w,
        });
        Ok(())
    }

    fn plant_state(&self) -> Option<PlantState> {
        Some(self.plant.truth().state())
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), SnapshotError> {
        visit_record(v, &mut self.record)?;
        self.plant
            .visit_bits(v)
            .map_err(|e| SnapshotError::Bits(e.to_string()))?;
        self.control.visit_bits(&mut PrefixedBits {
            prefix: self.kind,
            inner: v,
        });
        self.tracking.visit_bits(v);
        self.wrenches.visit_bits(v);
        self.watch.visit_bits(v);
        self.clearance.visit_bits(v);
        if let Some((monitor, _)) = self.monitor.as_mut() {
            monitor.visit_bits(v);
        }
        Ok(())
    }
}
