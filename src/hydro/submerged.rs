//! Submerged volume, centre of buoyancy and wetted area (placeholder: being written).
