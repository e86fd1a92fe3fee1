//! Ice–water interaction (physics §6): submerged geometry of dilated bodies, buoyancy, drag,
//! added mass, current and wind.

pub mod submerged;
