//! Mass properties of dilated solids. (placeholder: being written)
use nalgebra::{Matrix3, Point3};
use super::ConvexCore;

/// Volume, centroid and inertia of a dilated solid of unit density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Volume, m³.
    pub volume: f64,
    /// Centroid in the core's frame, m.
    pub centroid: Point3<f64>,
    /// Inertia tensor about the centroid per unit density, m⁵.
    pub inertia: Matrix3<f64>,
}

/// Mass properties of `core` dilated by `dilation_radius`.
pub fn dilated_mass_properties(core: &ConvexCore, dilation_radius: f64) -> MassProperties {
    let _ = (core, dilation_radius);
    todo!()
}
