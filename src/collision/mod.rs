//! Collision detection: broad phase and core-to-core closest features. Knows no force laws.

pub mod broad_phase;
