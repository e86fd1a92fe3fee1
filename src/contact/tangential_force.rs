//! Tangential force: incremental Mindlin spring with a Coulomb cap (physics §5, eqs. 3–4).
//!
//! The spring displacement ξ (world frame, m) is kept per contact pair across steps. Each
//! step it is rotated into the current tangent plane (keeping its length), incremented by the
//! tangential relative velocity times the step, and turned into the force
//! F_t = −k_t ξ − c_t v_t with k_t = r_sn S (S the normal law's tangent stiffness, so
//! k_t ∝ δ^{κ−1}) and c_t = η √(k_t m*). When |F_t| > μ F_n the pair slides: F_t is scaled to
//! μ F_n and ξ is set back to match it. The caller resets ξ to zero when the pair separates.

use nalgebra::Vector3;

/// Tangential force on body B (A gets the opposite), N, updating the spring `xi`.
///
/// `normal` unit from A to B; `relative_velocity` of B's surface against A's at the contact
/// point, m/s; `dt` s; `stiffness` k_t, N/m; `damping` c_t, N·s/m; `limit` μ F_n, N.
pub fn tangential_force(
    xi: &mut Vector3<f64>,
    normal: &Vector3<f64>,
    relative_velocity: &Vector3<f64>,
    dt: f64,
    stiffness: f64,
    damping: f64,
    limit: f64,
) -> Vector3<f64> {
    // Rotate the spring into the current tangent plane, keeping its length.
    let length = xi.norm();
    if length > 0.0 {
        let projected = *xi - normal * normal.dot(xi);
        let pn = projected.norm();
        *xi = if pn > 0.0 {
            projected * (length / pn)
        } else {
            Vector3::zeros()
        };
    }
    let vt = relative_velocity - normal * normal.dot(relative_velocity);
    *xi += vt * dt;
    let mut force = -*xi * stiffness - vt * damping;
    let magnitude = force.norm();
    if magnitude > limit {
        force *= if magnitude > 0.0 {
            limit / magnitude
        } else {
            0.0
        };
        *xi = if stiffness > 0.0 {
            -(force + vt * damping) / stiffness
        } else {
            Vector3::zeros()
        };
    }
    force
}
