//! Time integration: velocity Verlet for translation, a second-order quaternion scheme for
//! rotation with the full body-frame inertia.
//!
//! Translation (kick–drift–kick), m the mass plus the added mass: v ← v + (F/m) dt/2; x ← x + v dt; forces; v ← v + (F/m) dt/2.
//! Symplectic and second order.
//!
//! Rotation: the world-frame angular momentum L is kicked by the torque (L ← L + τ dt/2) and
//! the orientation drifts with the body-frame angular velocity ω_b = I⁻¹ Rᵀ L evaluated at the
//! half-step orientation (q_½ = q ⊗ exp(ω_b dt/2), then q ← q ⊗ exp(ω_b(q_½) dt)). Since L is
//! integrated in the world frame, the gyroscopic term ω × Iω of Euler's equations is carried
//! exactly by the change of frame; the scheme is second order and keeps |L| of a free body
//! exactly.

use nalgebra::{UnitQuaternion, Vector3};

use super::body::{Body, BodyKind};

/// Half kick: velocity and angular momentum by the stored force and torque over `half_dt`.
pub fn kick(body: &mut Body, half_dt: f64) {
    if body.kind == BodyKind::Dynamic {
        body.velocity += body.force * (half_dt / (body.mass + body.added_mass));
        body.angular_momentum += body.torque * half_dt;
        body.angular_velocity = body.world_inverse_inertia() * body.angular_momentum;
    }
}

/// Drift: position and orientation over `dt`.
pub fn drift(body: &mut Body, dt: f64) {
    match body.kind {
        BodyKind::Dynamic => {
            body.position += body.velocity * dt;
            let omega_body = |q: &UnitQuaternion<f64>, body: &Body| {
                body.inverse_inertia * q.inverse_transform_vector(&body.angular_momentum)
            };
            let q = body.orientation;
            let half = q * UnitQuaternion::from_scaled_axis(omega_body(&q, body) * (0.5 * dt));
            let q_new = q * UnitQuaternion::from_scaled_axis(omega_body(&half, body) * dt);
            body.orientation = UnitQuaternion::new_normalize(q_new.into_inner());
        }
        BodyKind::Kinematic => {
            body.position += body.velocity * dt;
            let spin: Vector3<f64> = body.angular_velocity * dt;
            body.orientation = UnitQuaternion::new_normalize(
                (UnitQuaternion::from_scaled_axis(spin) * body.orientation).into_inner(),
            );
        }
        BodyKind::Removed => {}
    }
}
