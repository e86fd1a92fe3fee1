//! Head-on collisions rebound with the input restitution in vertex–vertex, vertex–face and
//! face–face orientation (±5 %, the tolerance); with e = 1 and μ = 0 kinetic energy is
//! conserved to 1 %. Reference: the definition of the coefficient of restitution,
//! e = −(relative normal velocity after)/(before).

mod common;

use common::*;
use dilateddem::collision::ContactMode;
use nalgebra::{UnitQuaternion, Vector3};

const R: f64 = 0.05;
const SIDE: f64 = 1.0;
const CORE: f64 = SIDE - 2.0 * R;

/// Collides two cubes along z at 1 m/s closing speed; returns the measured restitution, the
/// kinetic energy ratio after/before, and the modes seen.
fn collide(
    qa: UnitQuaternion<f64>,
    qb: UnitQuaternion<f64>,
    ha: f64,
    hb: f64,
    restitution: f64,
) -> (f64, f64, Vec<ContactMode>) {
    let (mut w, m) = world(0.0, restitution, 0.0, 0.0);
    let (a, b) = stack_cubes(&mut w, m, SIDE, R, (qa, ha), (qb, hb), [0.0, 0.0, 1e-3]);
    w.body_mut(a).velocity = Vector3::new(0.0, 0.0, 0.5);
    w.body_mut(b).velocity = Vector3::new(0.0, 0.0, -0.5);
    let before = w.kinetic_energy();
    let mut modes = Vec::new();
    let dt = w.time_step();
    let steps = (0.2 / dt) as u64;
    for _ in 0..steps {
        w.step().unwrap();
        if let Some(mode) = w.contacts().iter().find_map(|c| c.mode) {
            if modes.last() != Some(&mode) {
                modes.push(mode);
            }
        }
    }
    assert!(
        w.contacts().iter().all(|c| c.mode.is_none()),
        "still in contact after 0.2 s"
    );
    let rel = w.bodies()[b as usize].velocity.z - w.bodies()[a as usize].velocity.z;
    (rel / 1.0, w.kinetic_energy() / before, modes)
}

/// Name, orientations of A and B, core half-heights along z, expected mode.
type Case = (
    &'static str,
    UnitQuaternion<f64>,
    UnitQuaternion<f64>,
    f64,
    f64,
    ContactMode,
);

fn cases() -> Vec<Case> {
    let id = UnitQuaternion::identity();
    let diag = CORE * 3f64.sqrt() / 2.0;
    vec![
        (
            "face–face",
            id,
            id,
            CORE / 2.0,
            CORE / 2.0,
            ContactMode::FaceFace,
        ),
        (
            "vertex–face",
            id,
            corner_towards(-Vector3::z()),
            CORE / 2.0,
            diag,
            ContactMode::VertexFace,
        ),
        (
            "vertex–vertex",
            corner_towards(Vector3::z()),
            corner_towards(-Vector3::z()),
            diag,
            diag,
            ContactMode::VertexVertex,
        ),
    ]
}

#[test]
fn head_on_collisions_rebound_with_the_input_restitution() {
    for (name, qa, qb, ha, hb, mode) in cases() {
        let (e, _, modes) = collide(qa, qb, ha, hb, 0.5);
        assert_eq!(modes, vec![mode], "{name}");
        eprintln!("{name}: restitution {e:.4} (input 0.5)");
        assert!(
            (e - 0.5).abs() <= 0.05 * 0.5,
            "{name}: restitution {e}, expected 0.5 ± 5 %"
        );
    }
}

#[test]
fn elastic_frictionless_collisions_conserve_kinetic_energy() {
    for (name, qa, qb, ha, hb, _) in cases() {
        let (e, energy, _) = collide(qa, qb, ha, hb, 1.0);
        eprintln!("{name}: kinetic energy after/before {energy:.5}");
        assert!(
            (energy - 1.0).abs() <= 0.01,
            "{name}: kinetic energy ratio {energy}"
        );
        assert!((e - 1.0).abs() <= 0.01, "{name}: restitution {e}");
    }
}
