//! What the held object can touch: its own shape and the fixed supports of the world.

use nalgebra::Vector3;

/// A fixed box the object can rest on (a table, a trestle), with its world-aligned faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Support {
    /// Centre of the box in the world (m).
    pub center: Vector3<f64>,
    /// Edge lengths along the world's axes (m).
    pub size: Vector3<f64>,
    /// Coulomb friction coefficient between the object and the box.
    pub friction: f64,
    /// Restitution coefficient between the object and the box (0: no bounce).
    pub restitution: f64,
}

/// The object's shape and the supports around it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surroundings {
    /// The object's box edges in {O} (m): its collision shape, centred on {O}.
    pub object_size: Vector3<f64>,
    /// The fixed supports; none is a world the object never touches.
    pub supports: Vec<Support>,
}
