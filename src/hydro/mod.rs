//! Ice–water interaction (physics §6): submerged geometry of dilated bodies, buoyancy, drag,
//! added mass, current and wind.

pub mod equilibrium;
pub mod forces;
pub mod submerged;
pub mod water;

pub use equilibrium::equilibrium_height;
pub use forces::{hydro_load, HydroLoad};
pub use water::{UniformFlow, Water};
