//! Floating equilibrium of a level body.

use nalgebra::{Point3, UnitQuaternion};

use super::submerged::{submerged, SubmergedGeometry};
use crate::geometry::DilatedShape;

/// Height of the centroid (m, world z) at which a level body of `shape` and `density`
/// (kg/m³) floats at rest in water of `water_density` (kg/m³): the submerged volume equals
/// its mass over the water density (Archimedes). Found by bisection to 1e-12 of the body's
/// size. A body denser than water gets the height at which it is just submerged.
pub fn equilibrium_height(shape: &DilatedShape, density: f64, water_density: f64) -> f64 {
    let geometry = SubmergedGeometry::new(shape);
    let target = (density / water_density).min(1.0) * shape.volume;
    let identity = UnitQuaternion::identity();
    let (mut lo, mut hi) = (-shape.bounding_radius, shape.bounding_radius);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // Higher centroid, less volume below the water.
        if submerged(&geometry, &Point3::new(0.0, 0.0, mid), &identity).volume > target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * shape.bounding_radius {
            break;
        }
    }
    0.5 * (lo + hi)
}
