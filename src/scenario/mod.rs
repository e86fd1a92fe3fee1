//! Scenario files (TOML): schema, validation, building a World. SKELETON.
