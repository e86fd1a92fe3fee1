//! A dilated shape: the Minkowski sum of a convex core and a sphere of radius r.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{dilated_mass_properties, ConvexCore, GeometryError};

/// A convex core dilated by a sphere, in its body frame: the origin is the centroid of the
/// dilated solid (not of the core), so that mass properties are those of the whole element.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct DilatedShape {
    /// The core polyhedron, body frame, m.
    pub core: ConvexCore,
    /// Dilation radius r, m.
    pub dilation_radius: f64,
    /// Volume of the dilated solid (Steiner formula), m³.
    pub volume: f64,
    /// Inertia tensor of the dilated solid per unit density about its centroid, body frame,
    /// m⁵ (multiply by the density for kg·m²).
    pub unit_inertia: Matrix3<f64>,
    /// Radius of a sphere about the origin that holds the dilated solid, m.
    pub bounding_radius: f64,
}

impl DilatedShape {
    /// Dilates `core` (given in any frame) by `dilation_radius` ≥ 0.
    ///
    /// Returns the shape in its centroidal body frame and the position of the dilated
    /// centroid in the frame `core` was given in (where to place the body), m.
    pub fn new(
        core: ConvexCore,
        dilation_radius: f64,
    ) -> Result<(Self, Vector3<f64>), GeometryError> {
        if !(dilation_radius.is_finite() && dilation_radius >= 0.0) {
            return Err(GeometryError::InvalidValue(format!(
                "dilation radius must be finite and ≥ 0, got {dilation_radius}"
            )));
        }
        let props = dilated_mass_properties(&core, dilation_radius);
        let centroid = props.centroid.coords;
        let core = core.translated(&-centroid);
        let bounding_radius = core.bounding_radius() + dilation_radius;
        Ok((
            Self {
                core,
                dilation_radius,
                volume: props.volume,
                unit_inertia: props.inertia,
                bounding_radius,
            },
            centroid,
        ))
    }
}
