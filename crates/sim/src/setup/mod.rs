//! What a scenario describes, built into the models the plant and the controllers take:
//! [`arm`] (the left arm and its actuators; the right arm is its mirror image), [`object`] (the
//! held object and its grasps), [`body`] (inertial parameters and poses as a file writes them) and
//! [`plant`] (the plant model, its rest state, its sensors and the engine `plant.engine` names).

pub mod arm;
pub mod body;
pub mod object;
pub mod plant;
