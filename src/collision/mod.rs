//! Collision detection: broad phase and core-to-core closest features. Knows no force laws.

pub mod broad_phase;
pub mod contact_geometry;
pub mod contact_merge;
pub mod core_distance;

pub use contact_geometry::{
    contact_geometry, BodyView, ContactGeometry, ContactMode, FacePatch, LinePatch, Patch,
};
