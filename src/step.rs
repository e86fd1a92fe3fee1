//! The step pipeline, written once, in order.
//!
//! One step of length dt (velocity Verlet, [`crate::dynamics::integrate`]):
//! 1. half kick with the forces of the current positions, then drift positions and
//!    orientations (prescribed motion for kinematic bodies);
//! 2. core vertices to the world frame;
//! 3. neighbour search when due: every `search_interval` steps, or as soon as any body has
//!    moved more than half the skin since the last search (so no contact is ever missed), or
//!    after bodies were edited;
//! 4. narrow phase and contact forces, in parallel, each pair into its own slot (update,
//!    create, drop contacts; tangential history kept, reset on separation);
//! 5. clear accumulators, then per body, in parallel, gravity plus the sum of its contacts
//!    in the fixed contact order (hydrodynamics, bonds and structure loads join here);
//! 6. second half kick; counters.
//!
//! Steps 4 and 5 are the only parallel reductions and both are order-fixed, so results are
//! bit-identical for any number of threads.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::collision::broad_phase::skin_exceeded;
use crate::collision::contact_geometry::{contact_or_separation, separated_along};
use crate::collision::BodyView;
use crate::contact::{normal_force, tangential_force};
use crate::dynamics::integrate::{drift, kick};
use crate::dynamics::BodyKind;
use crate::world::{pair_lookup, Contact, World};

/// A step could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A body's state became NaN or infinite (numerical blow-up: the time step is too large
    /// for the contact stiffness, or an input was not finite).
    #[error("numerical blow-up at t = {time} s: body {body} has a non-finite state")]
    NonFinite {
        /// Time at the start of the failed step, s.
        time: f64,
        /// First body found non-finite.
        body: usize,
    },
}

impl World {
    /// Advances the world by one time step.
    ///
    /// On error the world is left at the failed state; restore a snapshot to go on.
    pub fn step(&mut self) -> Result<(), StepError> {
        if !self.scratch.derived_valid {
            self.refresh_derived();
        }
        if !self.state.forces_current {
            self.update_forces(0.0);
        }
        let dt = self.scratch.time_step;
        let start_time = self.state.time;
        let bodies = &mut self.state.bodies;
        self.pool.install(|| {
            bodies.par_iter_mut().for_each(|b| {
                kick(b, 0.5 * dt);
                drift(b, dt);
            })
        });
        self.update_forces(dt);
        let bodies = &mut self.state.bodies;
        self.pool
            .install(|| bodies.par_iter_mut().for_each(|b| kick(b, 0.5 * dt)));
        self.state.steps += 1;
        self.state.time = start_time + dt;
        if let Some(body) = self.state.bodies.iter().position(|b| {
            !(b.position
                .coords
                .iter()
                .chain(b.velocity.iter())
                .all(|x| x.is_finite()))
        }) {
            return Err(StepError::NonFinite {
                time: start_time,
                body,
            });
        }
        Ok(())
    }

    /// Advances by `steps` steps.
    pub fn step_many(&mut self, steps: u64) -> Result<(), StepError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Computes contacts and body forces at the current state without moving anything
    /// (the tangential springs are not incremented). Bodies' `force`/`torque` and the
    /// contacts' `force`/`mode` then describe the current configuration.
    pub fn evaluate_forces(&mut self) {
        if !self.scratch.derived_valid {
            self.refresh_derived();
        }
        self.update_forces(0.0);
    }

    /// Contact and body forces at the current positions; `dt` increments the tangential
    /// springs (0 for the force evaluation before the first step).
    fn update_forces(&mut self, dt: f64) {
        self.update_world_vertices();
        if self.search_due() {
            self.search_neighbours();
        } else if !self.scratch.index_valid {
            // Restored from a snapshot: the pair list is part of the state; only the
            // per-body index is rebuilt.
            self.build_contact_index();
        }
        self.compute_contacts(dt);
        self.gather_forces();
        self.state.forces_current = true;
    }

    fn update_world_vertices(&mut self) {
        let shapes = &self.state.shapes;
        let bodies = &self.state.bodies;
        let out = &mut self.scratch.world_vertices;
        out.resize_with(bodies.len(), Vec::new);
        self.pool.install(|| {
            out.par_iter_mut()
                .zip(bodies.par_iter())
                .for_each(|(vertices, body)| {
                    let core = &shapes[body.shape as usize].core;
                    let rotation = body.orientation.to_rotation_matrix();
                    vertices.clear();
                    vertices.extend(
                        core.vertices
                            .iter()
                            .map(|v| body.position + rotation * v.coords),
                    );
                })
        });
    }

    fn search_due(&mut self) -> bool {
        let s = &self.state;
        if s.search_needed || s.search_positions.len() != s.bodies.len() {
            return true;
        }
        if s.steps - s.last_search_step >= u64::from(s.settings.search_interval.max(1)) {
            return true;
        }
        let centres = &mut self.scratch.centres;
        centres.clear();
        centres.extend(s.bodies.iter().map(|b| b.position));
        skin_exceeded(centres, &s.search_positions, self.scratch.skin)
    }

    /// Rebuilds the candidate pairs, keeping the history of pairs that persist.
    fn search_neighbours(&mut self) {
        let s = &mut self.state;
        let centres: Vec<Point3<f64>> = s.bodies.iter().map(|b| b.position).collect();
        let radii: Vec<f64> = s
            .bodies
            .iter()
            .map(|b| s.shapes[b.shape as usize].bounding_radius)
            .collect();
        let bodies = &s.bodies;
        let both_kinematic = |i: u32, j: u32| {
            bodies[i as usize].kind == BodyKind::Kinematic
                && bodies[j as usize].kind == BodyKind::Kinematic
        };
        self.scratch.broad_phase.find_pairs(
            &centres,
            &radii,
            self.scratch.skin,
            &mut self.scratch.pairs,
            both_kinematic,
        );
        // Merge the sorted new pairs with the sorted old contacts.
        let old = std::mem::take(&mut s.contacts);
        let mut merged = Vec::with_capacity(self.scratch.pairs.len());
        let mut k = 0;
        for &(a, b) in &self.scratch.pairs {
            while k < old.len() && (old[k].a, old[k].b) < (a, b) {
                k += 1;
            }
            if k < old.len() && (old[k].a, old[k].b) == (a, b) {
                merged.push(old[k].clone());
            } else {
                merged.push(Contact::new(a, b));
            }
        }
        s.contacts = merged;
        s.search_positions = centres;
        s.last_search_step = s.steps;
        s.searches += 1;
        s.search_needed = false;
        self.build_contact_index();
    }

    /// Per-body contact lists (CSR), in contact order.
    fn build_contact_index(&mut self) {
        let s = &self.state;
        let n = s.bodies.len();
        let offsets = &mut self.scratch.body_contact_offsets;
        offsets.clear();
        offsets.resize(n + 1, 0);
        for c in &s.contacts {
            offsets[c.a as usize + 1] += 1;
            offsets[c.b as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let list = &mut self.scratch.body_contacts;
        list.clear();
        list.resize(offsets[n], (0, false));
        let mut fill = offsets[..n].to_vec();
        for (index, c) in s.contacts.iter().enumerate() {
            list[fill[c.a as usize]] = (index as u32, false);
            fill[c.a as usize] += 1;
            list[fill[c.b as usize]] = (index as u32, true);
            fill[c.b as usize] += 1;
        }
        self.scratch.index_valid = true;
    }

    fn compute_contacts(&mut self, dt: f64) {
        let s = &mut self.state;
        let (bodies, shapes, vertices) = (&s.bodies, &s.shapes, &self.scratch.world_vertices);
        let (table, materials) = (&self.scratch.pair_table, s.materials.len());
        let contacts = &mut s.contacts;
        self.pool.install(|| {
            contacts.par_iter_mut().for_each(|c| {
                let (ba, bb) = (&bodies[c.a as usize], &bodies[c.b as usize]);
                let (sa, sb) = (&shapes[ba.shape as usize], &shapes[bb.shape as usize]);
                let apart = (bb.position - ba.position).norm_squared()
                    >= (sa.bounding_radius + sb.bounding_radius).powi(2);
                let geometry = if apart {
                    None
                } else {
                    let view_a = BodyView {
                        core: &sa.core,
                        vertices: &vertices[c.a as usize],
                        radius: sa.dilation_radius,
                        centre: ba.position,
                    };
                    let view_b = BodyView {
                        core: &sb.core,
                        vertices: &vertices[c.b as usize],
                        radius: sb.dilation_radius,
                        centre: bb.position,
                    };
                    // Exact early-out: still separated along last step's axis.
                    if c.separating_axis != Vector3::zeros()
                        && separated_along(&view_a, &view_b, &c.separating_axis)
                    {
                        None
                    } else {
                        match contact_or_separation(&view_a, &view_b) {
                            Ok(g) => {
                                c.separating_axis = Vector3::zeros();
                                Some(g)
                            }
                            Err(axis) => {
                                c.separating_axis = axis;
                                None
                            }
                        }
                    }
                };
                let Some(g) = geometry else {
                    c.spring = Vector3::zeros();
                    c.mode = None;
                    c.overlap = 0.0;
                    c.force = Vector3::zeros();
                    return;
                };
                let p = pair_lookup(table, materials, ba, bb);
                let relative = bb.point_velocity(&g.point) - ba.point_velocity(&g.point);
                let approach = -relative.dot(&g.normal);
                let effective_mass = match (ba.kind, bb.kind) {
                    (BodyKind::Kinematic, _) => bb.mass,
                    (_, BodyKind::Kinematic) => ba.mass,
                    _ => ba.mass * bb.mass / (ba.mass + bb.mass),
                };
                let n = normal_force(&g.patch, g.overlap, approach, effective_mass, p);
                let kt = p.stiffness_ratio * n.stiffness;
                let eta = if n.linear {
                    p.damping_linear
                } else {
                    p.damping_hertz
                };
                let ct = eta * (kt * effective_mass).sqrt();
                let ft = tangential_force(
                    &mut c.spring,
                    &g.normal,
                    &relative,
                    dt,
                    kt,
                    ct,
                    p.friction * n.magnitude,
                );
                c.force = g.normal * n.magnitude + ft;
                c.point = n.point;
                c.mode = Some(g.mode);
                c.overlap = g.overlap;
            })
        });
    }

    fn gather_forces(&mut self) {
        let s = &mut self.state;
        let gravity = s.settings.gravity;
        let (contacts, list, offsets) = (
            &s.contacts,
            &self.scratch.body_contacts,
            &self.scratch.body_contact_offsets,
        );
        let bodies = &mut s.bodies;
        self.pool.install(|| {
            bodies.par_iter_mut().enumerate().for_each(|(i, body)| {
                let mut force = match body.kind {
                    BodyKind::Dynamic => gravity * body.mass,
                    BodyKind::Kinematic => Vector3::zeros(),
                };
                let mut torque = Vector3::zeros();
                for &(index, is_b) in &list[offsets[i]..offsets[i + 1]] {
                    let c = &contacts[index as usize];
                    if c.mode.is_none() {
                        continue;
                    }
                    let f = if is_b { c.force } else { -c.force };
                    force += f;
                    torque += (c.point - body.position).cross(&f);
                }
                body.force = force;
                body.torque = torque;
            })
        });
    }
}
