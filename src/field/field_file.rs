//! The ice field file (JSON), interfaces.md: written by `dilateddem field`, read with
//! `kind = "file"`.
//!
//! [`IceField::write`] writes pretty JSON with shortest round-trip floats and
//! [`IceField::read`] parses with `float_roundtrip`, so a field written and read back is equal
//! bit for bit. Reading reports JSON errors with their line and column and the floe they are
//! in, and then validates the values ([`IceField::validate`]).

use std::path::Path;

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
    /// simulated). Optional in a file (default 0).
    #[serde(default)]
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

impl IceField {
    /// Reads a field file (interfaces.md "Ice field file (JSON)").
    ///
    /// Errors: the file cannot be read ([`FieldError::Io`]); invalid JSON (NaN and Infinity
    /// included), a missing `polygon` or `thickness`, an unknown key or a wrong type, with line
    /// and column and the floe index where known; or a value out of range (see
    /// [`IceField::validate`]) ([`FieldError::Invalid`]). Messages start with the path.
    pub fn read(path: &Path) -> Result<IceField, FieldError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FieldError::Io {
            path: shown.clone(),
            message: format!("cannot read the ice field file: {e}"),
        })?;
        let invalid = |message: String| FieldError::Invalid {
            path: shown.clone(),
            message,
        };
        let field: IceField = match serde_json::from_str(&text) {
            Ok(field) => field,
            Err(e) => {
                let location = if e.line() > 0 {
                    format!(" (line {}, column {})", e.line(), e.column())
                } else {
                    String::new()
                };
                let message = match e.classify() {
                    serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
                        format!("invalid JSON: {e} (NaN and Infinity are not JSON numbers)")
                    }
                    _ => match locate_floe_error(&text) {
                        Some((index, inner)) => format!("floes[{index}]: {inner}{location}"),
                        None => format!("{e}"),
                    },
                };
                return Err(invalid(message));
            }
        };
        field.validate().map_err(invalid)?;
        Ok(field)
    }

    /// Writes the field as pretty JSON (after [`IceField::validate`], so what is written
    /// reads back).
    ///
    /// Errors: an invalid field ([`FieldError::Invalid`]); the file cannot be written
    /// ([`FieldError::Io`]).
    pub fn write(&self, path: &Path) -> Result<(), FieldError> {
        let shown = path.display().to_string();
        self.validate().map_err(|message| FieldError::Invalid {
            path: shown.clone(),
            message,
        })?;
        let mut text = serde_json::to_string_pretty(self).map_err(|e| FieldError::Invalid {
            path: shown.clone(),
            message: format!("cannot serialise the field: {e}"),
        })?;
        text.push('\n');
        std::fs::write(path, text).map_err(|e| FieldError::Io {
            path: shown,
            message: format!("cannot write the ice field file: {e}"),
        })
    }

    /// Checks the values: every number finite, `dilation_radius` ≥ 0, every polygon with at
    /// least 3 points, every thickness > 0. The message names the floe index and key, e.g.
    /// `floes[3].thickness: must be > 0, got -0.5`. (Convexity and the dilation radius are
    /// checked where the floes are built.)
    pub fn validate(&self) -> Result<(), String> {
        let r = self.dilation_radius;
        if !(r.is_finite() && r >= 0.0) {
            return Err(format!("dilation_radius: must be finite and ≥ 0, got {r}"));
        }
        for (i, floe) in self.floes.iter().enumerate() {
            if floe.polygon.len() < 3 {
                return Err(format!(
                    "floes[{i}].polygon: needs at least 3 points, got {}",
                    floe.polygon.len()
                ));
            }
            for (k, p) in floe.polygon.iter().enumerate() {
                if !(p[0].is_finite() && p[1].is_finite()) {
                    return Err(format!(
                        "floes[{i}].polygon[{k}]: must be finite, got [{}, {}]",
                        p[0], p[1]
                    ));
                }
            }
            let h = floe.thickness;
            if !h.is_finite() {
                return Err(format!("floes[{i}].thickness: must be finite, got {h}"));
            }
            if h <= 0.0 {
                return Err(format!("floes[{i}].thickness: must be > 0, got {h}"));
            }
            if let Some(z) = floe.z {
                if !z.is_finite() {
                    return Err(format!("floes[{i}].z: must be finite, got {z}"));
                }
            }
            for (key, v) in [
                ("velocity", floe.velocity),
                ("angular_velocity", floe.angular_velocity),
            ] {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(format!(
                        "floes[{i}].{key}: must be finite, got [{}, {}, {}]",
                        v[0], v[1], v[2]
                    ));
                }
            }
        }
        Ok(())
    }
}

/// For a file that is valid JSON but not a valid field: the first floe that does not
/// deserialise, and why.
fn locate_floe_error(text: &str) -> Option<(usize, String)> {
    let value: serde_json::Value = serde_json::from_str(text).ok()?;
    let floes = value.get("floes")?.as_array()?;
    floes.iter().enumerate().find_map(|(i, floe)| {
        serde_json::from_value::<FloeSpec>(floe.clone())
            .err()
            .map(|e| (i, e.to_string()))
    })
}
