//! Ice fields (physics §2): Voronoi generation of broken-ice floes and field files (JSON,
//! interfaces.md "Ice field file").

pub mod field_file;
pub mod voronoi;

pub use field_file::{FieldError, FloeSpec, IceField};
pub use voronoi::{generate, FieldReport, Thickness, VoronoiParams};
