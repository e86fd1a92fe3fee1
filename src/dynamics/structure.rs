//! Rigid structures (physics §3): a triangle mesh with prescribed motion, and the ice load on
//! it.
//!
//! Each triangle becomes a thin dilated element: a prism core of the triangle and a copy set
//! back into the structure by the dilation radius, dilated by that radius, as a kinematic
//! body. The structure's surface seen by the ice is therefore the mesh moved out by the
//! dilation radius. Contacts of one floe with the triangles of one structure are merged by
//! plane in the step (`contact_merge`), so neither the triangulation of a flat wall nor the
//! shared edges and vertices of neighbouring triangles change the load.
//!
//! Motion is kinematic (infinite mass): the reference point moves with the structure's
//! velocity and the orientation with its angular velocity (world frame), exactly for constant
//! rates, or follows poses set from outside (the FMU) at any time.
//!
//! Loads are accumulated as impulses with the trapezoidal rule of the velocity-Verlet scheme,
//! so the mean over a sampling interval (impulse / interval) is exactly the momentum the ice
//! received from the structure over it.

use nalgebra::{Point3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Load accumulated since the last [`crate::World::take_structure_load`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadAccumulator {
    /// ∫ F dt, world frame, N·s.
    pub force_impulse: Vector3<f64>,
    /// ∫ M dt about the reference point, world frame, N·m·s.
    pub moment_impulse: Vector3<f64>,
    /// ∫ F dt in the structure's body frame, N·s.
    pub body_force_impulse: Vector3<f64>,
    /// ∫ M dt in the structure's body frame, N·m·s.
    pub body_moment_impulse: Vector3<f64>,
    /// Time accumulated, s.
    pub duration: f64,
    /// Largest instantaneous |F|, N.
    pub peak_force: f64,
}

impl LoadAccumulator {
    /// Adds a mean load over an interval (its impulse, its duration and its peak): consumers
    /// that need longer intervals than the world's (a sampling interval, a communication
    /// step) add up the pieces they take from [`Structure::take_sample`].
    pub fn add(&mut self, piece: &LoadSample) {
        self.force_impulse += piece.force * piece.duration;
        self.moment_impulse += piece.moment * piece.duration;
        self.body_force_impulse += piece.body_force * piece.duration;
        self.body_moment_impulse += piece.body_moment * piece.duration;
        self.duration += piece.duration;
        self.peak_force = self.peak_force.max(piece.peak_force);
    }

    /// The mean load over the accumulated time (zero for no time), with `contacts` as the
    /// contact count at the end.
    pub fn sample(&self, contacts: u32) -> LoadSample {
        let mean = |v: Vector3<f64>| {
            if self.duration > 0.0 {
                v / self.duration
            } else {
                Vector3::zeros()
            }
        };
        LoadSample {
            force: mean(self.force_impulse),
            moment: mean(self.moment_impulse),
            body_force: mean(self.body_force_impulse),
            body_moment: mean(self.body_moment_impulse),
            peak_force: self.peak_force,
            contacts,
            duration: self.duration,
        }
    }
}

/// The instantaneous load at the end of a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct InstantLoad {
    /// Force of the ice on the structure, world frame, N.
    pub force: Vector3<f64>,
    /// Moment about the reference point, world frame, N·m.
    pub moment: Vector3<f64>,
    /// The same in the body frame.
    pub body_force: Vector3<f64>,
    /// The same in the body frame.
    pub body_moment: Vector3<f64>,
    /// Ice–structure contacts (merged by plane).
    pub contacts: u32,
}

/// Mean load over a sampling interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadSample {
    /// Mean force, world frame, N.
    pub force: Vector3<f64>,
    /// Mean moment about the reference point, world frame, N·m.
    pub moment: Vector3<f64>,
    /// Mean force, body frame (surge, sway, heave), N.
    pub body_force: Vector3<f64>,
    /// Mean moment, body frame (roll, pitch, yaw), N·m.
    pub body_moment: Vector3<f64>,
    /// Largest instantaneous |F| in the interval, N.
    pub peak_force: f64,
    /// Contacts at the end of the interval.
    pub contacts: u32,
    /// Length of the interval, s.
    pub duration: f64,
}

/// A rigid structure made of triangle elements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    /// Name (the results' column prefix).
    pub name: String,
    /// Reference point, world frame, m (loads' moments are about it).
    pub position: Point3<f64>,
    /// Orientation: body frame to world frame.
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the reference point, world frame, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, world frame, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Dilation radius of the triangle elements, m.
    pub dilation_radius: f64,
    /// The triangle elements' body indices.
    pub elements: Vec<u32>,
    /// Each element's centroid in the structure's body frame, m.
    pub element_offsets: Vec<Vector3<f64>>,
    /// Each element's plane: elements on one plane (coplanar triangles) share the number.
    pub element_planes: Vec<u32>,
    /// Outward unit normal of each plane, body frame.
    pub plane_normals: Vec<Vector3<f64>>,
    /// Load of the last step.
    pub last: InstantLoad,
    /// Load accumulated since the last sample was taken.
    pub accumulated: LoadAccumulator,
}

impl Structure {
    /// Numbers the planes of a mesh's triangles: coplanar triangles (normals within 1e-6 rad
    /// and offsets within 1e-9 of the mesh size) share one number, in order of first use.
    /// Returns each triangle's plane number and each plane's outward unit normal.
    pub fn number_planes(
        mesh: &crate::geometry::triangle_mesh::TriangleMesh,
    ) -> (Vec<u32>, Vec<Vector3<f64>>) {
        let (lo, hi) = mesh.bounding_box();
        let tolerance = 1e-9 * (hi - lo).norm().max(1e-12);
        let mut planes: Vec<(Vector3<f64>, f64)> = Vec::new();
        let ids = (0..mesh.triangles.len())
            .map(|t| {
                let n = mesh.normal(t);
                let offset = n.dot(&mesh.triangle(t)[0].coords);
                let found = planes
                    .iter()
                    .position(|(m, o)| m.dot(&n) > 1.0 - 5e-13 && (o - offset).abs() <= tolerance);
                found.unwrap_or_else(|| {
                    planes.push((n, offset));
                    planes.len() - 1
                }) as u32
            })
            .collect();
        (ids, planes.into_iter().map(|(n, _)| n).collect())
    }

    /// Moves the reference point and orientation on by `dt` with the current rates (exact for
    /// constant velocity and angular velocity).
    pub fn advance(&mut self, dt: f64) {
        self.position += self.velocity * dt;
        let spin = UnitQuaternion::from_scaled_axis(self.angular_velocity * dt);
        self.orientation = UnitQuaternion::new_normalize((spin * self.orientation).into_inner());
    }

    /// World position and velocity of element `k`'s centroid.
    pub fn element_state(&self, k: usize) -> (Point3<f64>, Vector3<f64>) {
        let arm = self.orientation * self.element_offsets[k];
        (
            self.position + arm,
            self.velocity + self.angular_velocity.cross(&arm),
        )
    }

    /// Adds the load `now` at the end of a step of length `dt` (trapezoidal rule with the
    /// previous step's load).
    pub fn accumulate(&mut self, now: InstantLoad, dt: f64) {
        let (prev, acc) = (&self.last, &mut self.accumulated);
        acc.force_impulse += (prev.force + now.force) * (0.5 * dt);
        acc.moment_impulse += (prev.moment + now.moment) * (0.5 * dt);
        acc.body_force_impulse += (prev.body_force + now.body_force) * (0.5 * dt);
        acc.body_moment_impulse += (prev.body_moment + now.body_moment) * (0.5 * dt);
        acc.duration += dt;
        acc.peak_force = acc.peak_force.max(now.force.norm());
        self.last = now;
    }

    /// The mean load since the last call, and a fresh accumulator.
    pub fn take_sample(&mut self) -> LoadSample {
        std::mem::take(&mut self.accumulated).sample(self.last.contacts)
    }
}
