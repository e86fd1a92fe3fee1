//! The ice field file (JSON), interfaces.md: written by `dilateddem field`, read with
//! `kind = "file"`. SKELETON (types final; being completed by the field engineer).

use serde::{Deserialize, Serialize};

/// One floe of a field: its outer planform after dilation, world x, y (m), convex,
/// counter-clockwise, and its thickness (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloeSpec {
    /// Outer planform polygon (after dilation), world x and y, m.
    pub polygon: Vec<[f64; 2]>,
    /// Thickness h, m.
    pub thickness: f64,
    /// Height of the centroid, m; None: floating at rest at its equilibrium draft.
    #[serde(default)]
    pub z: Option<f64>,
    /// Initial velocity, world frame, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity, world frame, rad/s.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
}

/// A field of floes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IceField {
    /// Dilation radius the generator used, m (the scenario's `ice.dilation_radius` is the one
    /// simulated).
    pub dilation_radius: f64,
    /// The floes.
    pub floes: Vec<FloeSpec>,
}

/// What is wrong with a field or its file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The file's content is not a valid field (with line and column where known).
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong, naming the floe index and key (and line/column when known).
        message: String,
    },
    /// Generation parameters out of range.
    #[error("{0}")]
    Parameters(String),
}
