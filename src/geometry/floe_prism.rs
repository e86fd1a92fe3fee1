//! Element builders (placeholder: being written).
use nalgebra::Vector3;
use super::{ConvexCore, GeometryError};

/// Core of a floe prism.
pub fn floe_prism_core(planform: &[[f64; 2]], thickness: f64, dilation_radius: f64) -> Result<ConvexCore, GeometryError> {
    let _ = (planform, thickness, dilation_radius);
    todo!()
}

/// Core of a box.
pub fn box_core(size: Vector3<f64>, dilation_radius: f64) -> Result<ConvexCore, GeometryError> {
    let _ = (size, dilation_radius);
    todo!()
}
