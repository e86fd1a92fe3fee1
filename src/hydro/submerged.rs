//! Submerged volume, centre of buoyancy and wetted area (placeholder: being written).
//!
//! TEMPORARY STUB written by the integrator only so that the crate compiles while the real
//! implementation is written: replace this whole file. Its API is the one in the task.

use nalgebra::{Point3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::geometry::DilatedShape;

/// Precomputed per shape (body frame).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SubmergedGeometry {}

impl SubmergedGeometry {
    /// Placeholder.
    pub fn new(shape: &DilatedShape) -> Self {
        let _ = shape;
        Self {}
    }
}

/// The part below z = 0, world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Submerged {
    /// m³.
    pub volume: f64,
    /// m.
    pub centre: Point3<f64>,
    /// m².
    pub wetted_area: f64,
    /// m².
    pub exposed_top_area: f64,
}

/// Placeholder.
pub fn submerged(
    geometry: &SubmergedGeometry,
    position: &Point3<f64>,
    orientation: &UnitQuaternion<f64>,
) -> Submerged {
    let _ = (geometry, orientation);
    Submerged {
        centre: *position,
        ..Submerged::default()
    }
}
