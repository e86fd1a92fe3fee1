//! Hydrodynamic and wind loads on one floe (physics §6, eqs. 7–9).
//!
//! With V_sub, O_b, A_sub the submerged volume, centre of buoyancy and wetted area
//! ([`super::submerged`]), g the magnitude of gravity and ẑ = −gravity/g:
//! - buoyancy F_b = ρ_w g V_sub ẑ at O_b, moment r_b × F_b (eq. 7);
//! - drag F_d = −½ C_d^F ρ_w A_sub (v − v_w)|v − v_w| on the centroid velocity relative to the
//!   current (eq. 8; the vertical part damps heave);
//! - drag moment M_d = −½ C_d^M r_eff³ ρ_w A_sub ω|ω| (eq. 9), r_eff the mean distance from the
//!   centroid to the core vertices;
//! - added mass C_a ρ_w V_sub on the translational inertia (returned, applied by the integrator);
//! - wind F_a = ρ_a C_a A_top (v_a − v)|v_a − v| on the horizontal velocity, A_top the exposed
//!   upward-facing area (physics §6 decision).

use nalgebra::{Point3, Vector3};

use super::submerged::Submerged;
use super::water::Water;

/// Loads on one floe, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydroLoad {
    /// Force, N.
    pub force: Vector3<f64>,
    /// Moment about the centroid, N·m.
    pub torque: Vector3<f64>,
    /// Added mass C_a ρ_w V_sub, kg.
    pub added_mass: f64,
}

/// The loads on a floe with centroid `position`, velocity `velocity`, angular velocity `omega`
/// (world frame), submerged part `sub`, at time `time`; `gravity` the gravity vector (m/s²),
/// `effective_radius` r_eff (m).
#[allow(clippy::too_many_arguments)]
pub fn hydro_load(
    water: &Water,
    gravity: &Vector3<f64>,
    time: f64,
    position: &Point3<f64>,
    velocity: &Vector3<f64>,
    omega: &Vector3<f64>,
    sub: &Submerged,
    effective_radius: f64,
) -> HydroLoad {
    let g = gravity.norm();
    let up = if g > 0.0 { -gravity / g } else { Vector3::z() };
    let buoyancy = up * (water.density * g * sub.volume);
    let current = water.current.at(time);
    let relative = velocity - Vector3::new(current[0], current[1], 0.0);
    let drag = -relative
        * (0.5 * water.drag_coefficient * water.density * sub.wetted_area * relative.norm());
    let wind = water.wind.at(time);
    let air = Vector3::new(wind[0] - velocity.x, wind[1] - velocity.y, 0.0);
    let wind_force =
        air * (water.air_density * water.air_drag_coefficient * sub.exposed_top_area * air.norm());
    let drag_moment = -omega
        * (0.5
            * water.drag_moment_coefficient
            * effective_radius.powi(3)
            * water.density
            * sub.wetted_area
            * omega.norm());
    HydroLoad {
        force: buoyancy + drag + wind_force,
        torque: (sub.centre - position).cross(&buoyancy) + drag_moment,
        added_mass: water.added_mass_coefficient * water.density * sub.volume,
    }
}
