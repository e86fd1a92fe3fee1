//! Dynamics: bodies, time integration, the automatic time step.

pub mod body;
pub mod integrate;
pub mod time_step;

pub use body::{Body, BodyKind};
