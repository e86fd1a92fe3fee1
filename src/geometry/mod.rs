//! Geometry: convex cores, dilated shapes and their mass properties, element builders.
//!
//! Geometry knows no forces. Units: m; body frames have their origin at the centroid of the
//! dilated solid once a [`DilatedShape`] is built.

pub mod convex_core;
pub mod dilated_shape;
pub mod floe_prism;
pub mod mass_properties;
pub mod mesh_import;
pub mod triangle_mesh;

pub use convex_core::{ConvexCore, Edge, Face};
pub use dilated_shape::DilatedShape;
pub use floe_prism::{box_core, floe_prism_core};
pub use mass_properties::{dilated_mass_properties, MassProperties};

/// What is wrong with a shape built from user data.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A coordinate (or a size) is NaN or infinite.
    #[error("non-finite value at point {index}")]
    NonFinite {
        /// Index of the offending point.
        index: usize,
    },
    /// The points or polygon do not bound a volume or an area (collinear, coplanar, coincident).
    #[error("degenerate shape: {0}")]
    Degenerate(String),
    /// The polygon or face set is not convex.
    #[error("not convex at point {index}")]
    NonConvex {
        /// Index of the first point found outside the convex hull of the others.
        index: usize,
    },
    /// The shape is too thin for its dilation radius (physics §1: r < h/2 and inradius > r).
    #[error("too thin for the dilation radius: {0}")]
    TooThin(String),
    /// Too many points for a core.
    #[error("{count} points given, a core takes at most {max}")]
    TooManyPoints {
        /// Points given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A size or radius is out of range (negative, zero where positive is needed).
    #[error("invalid value: {0}")]
    InvalidValue(String),
}
