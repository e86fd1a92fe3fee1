//! Boundaries (physics §9): periodic seams keep momentum and give the same contact force as
//! away from the seam; a free boundary removes and reports leaving floes; rigid and elastic
//! walls keep floes in.

mod common;

use common::*;
use dilateddem::contact::Material;
use dilateddem::dynamics::{BodyKind, Boundary, BoundaryKind};
use dilateddem::{World, WorldSettings};
use nalgebra::{UnitQuaternion, Vector3};

const REGION: [[f64; 2]; 2] = [[-10.0, -10.0], [10.0, 10.0]];

fn bounded_world(kind: BoundaryKind) -> (World, u32) {
    let settings = WorldSettings {
        gravity: Vector3::zeros(),
        threads: 1,
        boundary: Some(Boundary {
            kind,
            region: REGION,
        }),
        ..WorldSettings::default()
    };
    world_from(settings, 0.5, 0.3)
}

#[test]
fn a_floe_crossing_a_periodic_seam_keeps_its_momentum_exactly() {
    let (mut w, m) = bounded_world(BoundaryKind::Periodic);
    let id = UnitQuaternion::identity();
    let floe = add_box(
        &mut w,
        m,
        BodyKind::Dynamic,
        [1.0, 1.0, 0.5],
        0.05,
        [9.7, 9.8, 0.0],
        id,
    );
    let velocity = Vector3::new(1.0, 0.7, 0.0);
    w.body_mut(floe).velocity = velocity;
    let steps = (1.0 / w.time_step()) as u64;
    w.step_many(steps).unwrap();
    let b = &w.bodies()[floe as usize];
    assert_eq!(b.velocity, velocity, "velocity changed across the seam");
    // Wrapped into the region on both axes: x ≈ 9.7 + 1 − 20, y ≈ 9.8 + 0.7 − 20.
    assert!(
        b.position.x < -9.0 && b.position.y < -9.0,
        "not wrapped: {:?}",
        b.position
    );
    let travelled = w.time() * velocity;
    assert!((b.position.x - (9.7 + travelled.x - 20.0)).abs() < 1e-9);
    assert!((b.position.y - (9.8 + travelled.y - 20.0)).abs() < 1e-9);
}

/// Two cubes pressed face to face along x with overlap 1 mm, the pair centred at `x`.
fn pressed_pair(x: f64) -> (f64, Vector3<f64>, Vector3<f64>) {
    let (mut w, m) = bounded_world(BoundaryKind::Periodic);
    let id = UnitQuaternion::identity();
    let wrap = |v: f64| if v >= 10.0 { v - 20.0 } else { v };
    let a = add_box(
        &mut w,
        m,
        BodyKind::Dynamic,
        [1.0; 3],
        0.05,
        [wrap(x - 0.4995), 0.2, 0.0],
        id,
    );
    let b = add_box(
        &mut w,
        m,
        BodyKind::Dynamic,
        [1.0; 3],
        0.05,
        [wrap(x + 0.4995), 0.2, 0.0],
        id,
    );
    w.evaluate_forces();
    let touching = w.contacts().iter().filter(|c| c.mode.is_some()).count();
    assert_eq!(touching, 1, "one contact expected at x = {x}");
    (
        touching as f64,
        w.bodies()[a as usize].force,
        w.bodies()[b as usize].force,
    )
}

#[test]
fn a_contact_across_the_periodic_seam_equals_the_same_contact_away_from_it() {
    let (_, fa, fb) = pressed_pair(0.0);
    let (_, sa, sb) = pressed_pair(10.0);
    assert!(fb.x > 1e5, "no contact force: {fb:?}");
    // Same geometry up to the rounding of the shifted coordinates: 1e-9 relative.
    assert!((sa - fa).norm() <= 1e-9 * fa.norm(), "{sa:?} vs {fa:?}");
    assert!((sb - fb).norm() <= 1e-9 * fb.norm(), "{sb:?} vs {fb:?}");
}

#[test]
fn a_floe_leaving_a_free_boundary_is_removed_and_reported() {
    let (mut w, m) = bounded_world(BoundaryKind::Free);
    let id = UnitQuaternion::identity();
    let leaving = add_box(
        &mut w,
        m,
        BodyKind::Dynamic,
        [1.0, 1.0, 0.5],
        0.05,
        [9.5, 0.0, 0.0],
        id,
    );
    let staying = add_box(
        &mut w,
        m,
        BodyKind::Dynamic,
        [1.0, 1.0, 0.5],
        0.05,
        [0.0, 0.0, 0.0],
        id,
    );
    w.body_mut(leaving).velocity = Vector3::new(2.0, 0.0, 0.0);
    w.body_mut(staying).velocity = Vector3::new(0.1, 0.0, 0.0);
    let steps = (1.0 / w.time_step()) as u64;
    w.step_many(steps).unwrap();
    assert_eq!(w.bodies()[leaving as usize].kind, BodyKind::Removed);
    assert_eq!(w.bodies()[staying as usize].kind, BodyKind::Dynamic);
    let removals = w.removals();
    assert_eq!(removals.len(), 1);
    assert_eq!(removals[0].0, leaving);
    // It crossed x = 10 after 0.25 s.
    assert!(
        (removals[0].1 - 0.25).abs() < 2.0 * w.time_step(),
        "removed at {}",
        removals[0].1
    );
}

#[test]
fn rigid_and_elastic_walls_keep_floes_in() {
    for (kind, wall) in [
        (BoundaryKind::Rigid, Material::steel()),
        (BoundaryKind::Elastic, Material::sea_ice()),
    ] {
        let (mut w, m) = bounded_world(kind);
        let wall_material = w.add_material(wall).unwrap();
        let walls = w.add_walls(wall_material, 5.0).unwrap();
        assert_eq!(walls.len(), 4, "four walls without water");
        let id = UnitQuaternion::identity();
        let floe = add_box(
            &mut w,
            m,
            BodyKind::Dynamic,
            [1.0, 1.0, 0.5],
            0.05,
            [8.0, 8.5, 0.0],
            id,
        );
        w.body_mut(floe).velocity = Vector3::new(4.0, 3.0, 0.0);
        let steps = (1.5 / w.time_step()) as u64;
        for _ in 0..steps {
            w.step().unwrap();
            let p = w.bodies()[floe as usize].position;
            assert!(
                p.x.abs() < 10.0 && p.y.abs() < 10.0,
                "{kind:?}: floe left through a wall at {p:?}"
            );
        }
        let v = w.bodies()[floe as usize].velocity;
        assert!(
            v.x < 0.0 && v.y < 0.0,
            "{kind:?}: floe did not rebound from both walls: {v:?}"
        );
    }
}

#[test]
fn the_sea_bed_bounds_the_domain_below() {
    let settings = WorldSettings {
        threads: 1,
        water: Some(dilateddem::hydro::Water {
            depth: 3.0,
            ..Default::default()
        }),
        boundary: Some(Boundary {
            kind: BoundaryKind::Free,
            region: REGION,
        }),
        ..WorldSettings::default()
    };
    let mut w = World::new(settings).unwrap();
    let m = w.add_material(Material::sea_ice()).unwrap();
    w.add_sea_bed(m).unwrap();
    // A block denser than water sinks and comes to rest on the bed at z = −3 m.
    let (shape, _) = dilateddem::geometry::DilatedShape::new(
        dilateddem::geometry::box_core(Vector3::new(1.0, 1.0, 0.5), 0.05).unwrap(),
        0.05,
    )
    .unwrap();
    let s = w.add_shape(shape);
    let block = w
        .add_body(
            s,
            m,
            BodyKind::Dynamic,
            2500.0,
            nalgebra::Point3::new(0.0, 0.0, -1.0),
            UnitQuaternion::identity(),
        )
        .unwrap();
    while w.time() < 8.0 {
        w.step().unwrap();
    }
    let z = w.bodies()[block as usize].position.z;
    assert!(
        (z - (-3.0 + 0.25)).abs() < 0.01,
        "block rests at z = {z}, the bed is at −3 m"
    );
}
