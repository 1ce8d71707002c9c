//! What a machine and its controller exchange once per control period: the sensor readings the
//! controller may see, and the valve commands it returns. Nothing else crosses between the plant
//! (simulated or real) and the controller; in particular no rate is measured, and no true state.

use crate::body_tree::{DOF, JointVector};
use crate::spatial::Wrench;

/// Valve commands are normalised spool openings: ±`COMMAND_RANGE` is a fully open valve. The
/// actuator controller clips its command to this range, and the valve model saturates there.
pub const COMMAND_RANGE: f64 = 1.0;

/// One sample of one arm's sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmMeasurements {
    /// Joint encoders (rad).
    pub q: JointVector,
    /// Actuator strokes: cylinder stroke (m) or vane angle (rad), per joint.
    pub strokes: [f64; DOF],
    /// Chamber pressures (p_a, p_b) per joint (Pa).
    pub pressures: [[f64; 2]; DOF],
    /// Wrist force/torque sensor: the wrench the flange applies to what it holds, flange axes.
    pub wrist: Wrench,
    /// Supply pressure transducer p_S (Pa, absolute): the pressure the valves' P ports see, which
    /// the actuator controllers use in the valve map instead of the nominal value.
    pub supply: f64,
}

/// One sample of both arms' sensors; arm 1 (index 0) is the left arm, holding the object at {T1}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// Joint encoders (rad).
    pub q: [JointVector; 2],
    /// Actuator strokes: cylinder stroke (m) or vane angle (rad), per joint.
    pub strokes: [[f64; DOF]; 2],
    /// Chamber pressures (p_a, p_b) per joint (Pa).
    pub pressures: [[[f64; 2]; DOF]; 2],
    /// Wrist force/torque sensors: ^{Ti}F, the wrench arm i applies to the object, in {Ti} axes.
    pub wrist: [Wrench; 2],
    /// Supply pressure transducer p_S (Pa, absolute): one for the machine, both arms sharing
    /// one supply.
    pub supply: f64,
}

impl Measurements {
    /// The sensors of arm `i` (0 = left, 1 = right).
    pub fn arm(&self, i: usize) -> ArmMeasurements {
        ArmMeasurements {
            q: self.q[i],
            strokes: self.strokes[i],
            pressures: self.pressures[i],
            wrist: self.wrist[i],
            supply: self.supply,
        }
    }

    /// Replaces the sensors of arm `i` with `m`; the supply reading, which the arms share, stays.
    pub fn set_arm(&mut self, i: usize, m: &ArmMeasurements) {
        self.q[i] = m.q;
        self.strokes[i] = m.strokes;
        self.pressures[i] = m.pressures;
        self.wrist[i] = m.wrist;
    }
}

/// Valve commands of both arms, per joint, within ±[`COMMAND_RANGE`] (arm 1 first).
pub type ValveCommands = [[f64; DOF]; 2];
