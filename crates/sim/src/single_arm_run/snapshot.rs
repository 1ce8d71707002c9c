//! A single-arm run's snapshot: the run cloned without its log's rows.

use super::SingleArmRun;
use crate::snapshot::{
    Frozen, Prefixed, PrefixedBits, Snapshot, SnapshotError, StateVisitor, Writer, restore_run,
    visit_arm_controller, visit_arm_controller_bits, visit_arm_state, visit_record,
};
use dualarm_model::bits::BitsVisitor;
use dualarm_plant::error::PlantError;
use dualarm_plant::state::PlantState;
use std::any::Any;

impl SingleArmRun {
    /// Every part cloned but the log's rows. Each field is named, so that a field added to the
    /// run is a compile error here until its snapshot is decided.
    fn without_rows(&self) -> Self {
        Self {
            plant: self.plant.clone(),
            controller: self.controller.clone(),
            state: self.state,
            path: self.path.clone(),
            grasp: self.grasp,
            channels: self.channels,
            tracking: self.tracking.clone(),
            watch: self.watch.clone(),
            record: self.record.without_rows(),
            valves: self.valves.clone(),
            link_mass_nominal: self.link_mass_nominal,
            payload_mass: self.payload_mass,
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
            "a snapshot of a dual-arm run",
            Self::without_rows,
        )
    }
}

impl Frozen for SingleArmRun {
    fn duplicate(&self) -> Box<dyn Frozen> {
        Box::new(self.without_rows())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn states(&self, v: &mut dyn StateVisitor) {
        visit_arm_state(v, "arm1", &mut self.plant.state());
        let mut state = self.state;
        visit_arm_controller(
            &mut Prefixed {
                prefix: "vdc",
                inner: v,
            },
            1,
            &mut state,
        );
    }

    fn set_states(&mut self, w: &mut Writer<'_>) -> Result<(), PlantError> {
        let mut arm = self.plant.state();
        visit_arm_state(w, "arm1", &mut arm);
        if w.changed() > 0 {
            self.plant.replace_state(&arm)?;
        }
        visit_arm_controller(
            &mut Prefixed {
                prefix: "vdc",
                inner: w,
            },
            1,
            &mut self.state,
        );
        Ok(())
    }

    fn plant_state(&self) -> Option<PlantState> {
        None
    }

    fn visit_bits(&mut self, v: &mut dyn BitsVisitor) -> Result<(), SnapshotError> {
        visit_record(v, &mut self.record)?;
        self.plant
            .visit_bits(v)
            .map_err(|e| SnapshotError::Bits(e.to_string()))?;
        visit_arm_controller_bits(
            &mut PrefixedBits {
                prefix: "vdc",
                inner: v,
            },
            1,
            &mut self.state,
        );
        self.tracking.visit_bits(v);
        self.watch.visit_bits(v);
        if let Some((monitor, _)) = self.monitor.as_mut() {
            monitor.visit_bits(v);
        }
        Ok(())
    }
}
