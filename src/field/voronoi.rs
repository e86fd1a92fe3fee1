//! Voronoi ice fields. SKELETON (signatures final; being completed by the field engineer).

use serde::{Deserialize, Serialize};

use super::{FieldError, IceField};

/// Floe thickness: one value, or a distribution sampled per floe from the field's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Thickness {
    /// Every floe the same, m.
    Value(f64),
    /// Uniform between `min` and `max`, m.
    Uniform {
        /// Smallest, m.
        min: f64,
        /// Largest, m.
        max: f64,
    },
    /// Normal with `mean` and `std`, truncated to [`min`, `max`] when given, m.
    Normal {
        /// Mean, m.
        mean: f64,
        /// Standard deviation, m.
        std: f64,
    },
}

/// Parameters of a Voronoi field.
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiParams {
    /// Lower and upper corners (x, y) of the region, m.
    pub region: [[f64; 2]; 2],
    /// Number of floes (Voronoi seeds).
    pub floes: usize,
    /// Thickness, m.
    pub thickness: Thickness,
    /// Target ice concentration (area fraction of the region), in (0, 1].
    pub concentration: f64,
    /// Regularity: 0 = fully random seeds, 1 = regular (Lloyd-relaxed) cells.
    pub regularity: f64,
    /// Random seed (portable: the same field on any platform).
    pub seed: u64,
    /// Dilation radius, m: no floe may be thinner than twice it.
    pub dilation_radius: f64,
}

/// What the generator did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FieldReport {
    /// Floes in the field.
    pub floes: usize,
    /// Achieved concentration.
    pub concentration: f64,
    /// Mean floe area, m².
    pub mean_area: f64,
    /// Cells merged or dropped as slivers, with the reason.
    pub removed: Vec<String>,
}

/// Generates a field.
pub fn generate(params: &VoronoiParams) -> Result<(IceField, FieldReport), FieldError> {
    let _ = params;
    Err(FieldError::Parameters("not implemented yet".into()))
}
