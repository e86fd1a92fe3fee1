//! Broad phase (placeholder: being written).
