//! Results are bit-identical for 1 and 2 threads, and a snapshot taken mid-run (between two neighbour searches) and restored
//! (through bincode bytes, as a checkpoint or an FMU state would be) continues bit for bit.

mod common;

use common::*;
use dilateddem::dynamics::BodyKind;
use dilateddem::{World, WorldState};
use nalgebra::{UnitQuaternion, Vector3};

/// A 200-floe pile: 5 layers of 40 irregular hexagonal floes falling onto a floor, closing
/// the 1 cm gaps between layers within the first steps.
fn pile(threads: usize) -> World {
    let (mut w, m) = world_with_threads(9.81, 0.3, 0.3, 0.0, threads);
    add_box(
        &mut w,
        m,
        BodyKind::Kinematic,
        [40.0, 40.0, 1.0],
        0.05,
        [0.0, 0.0, -0.5],
        UnitQuaternion::identity(),
    );
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let h = 0.4;
    for layer in 0..5 {
        for i in 0..8 {
            for j in 0..5 {
                let centre = [
                    i as f64 * 2.1 - 7.35 + 0.3 * layer as f64,
                    j as f64 * 2.1 - 4.2,
                    0.01 + layer as f64 * (h + 0.01) + h / 2.0,
                ];
                let polygon: Vec<[f64; 2]> = (0..6)
                    .map(|k| {
                        let angle =
                            (k as f64 + 0.3 * (random() - 0.5)) * std::f64::consts::PI / 3.0;
                        let radius = 1.0 - 0.1 * random();
                        [radius * angle.cos(), radius * angle.sin()]
                    })
                    .collect();
                let body = add_floe(&mut w, m, &polygon, h, 0.04, centre);
                w.body_mut(body).velocity =
                    Vector3::new(0.2 * (random() - 0.5), 0.2 * (random() - 0.5), -0.5);
            }
        }
    }
    assert_eq!(w.bodies().len(), 201);
    w
}

/// The state's bytes, with the thread count (a setting, not a result) normalised.
fn bytes(state: &WorldState) -> Vec<u8> {
    let mut state = state.clone();
    state.settings.threads = 0;
    bincode::serialize(&state).unwrap()
}

/// Asserts identical bits, naming the first body that differs.
fn assert_same(a: &World, b: &World, what: &str) {
    if bytes(&a.snapshot()) != bytes(&b.snapshot()) {
        let first =
            a.bodies().iter().zip(b.bodies()).position(|(x, y)| {
                bincode::serialize(x).unwrap() != bincode::serialize(y).unwrap()
            });
        panic!("{what}: states differ (first differing body: {first:?})");
    }
}

#[test]
fn one_and_two_threads_give_identical_bits_and_a_restored_snapshot_continues_exactly() {
    let mut one = pile(1);
    let mut two = pile(2);
    assert_eq!(two.threads(), 2);
    // 505: between two scheduled neighbour searches, so the restore must carry the pair list.
    one.step_many(505).unwrap();
    two.step_many(505).unwrap();
    assert_same(&one, &two, "1 and 2 threads at step 505");
    let checkpoint = bincode::serialize(&two.snapshot()).unwrap();
    one.step_many(495).unwrap();
    two.step_many(495).unwrap();
    assert_same(&one, &two, "1 and 2 threads at step 1000");
    // The run did something: contacts formed and bodies moved.
    let touching = one.contacts().iter().filter(|c| c.mode.is_some()).count();
    assert!(touching > 50, "only {touching} contacts in the pile");
    // Restore the step-505 checkpoint into a new world (2 threads) and continue.
    let state: WorldState = bincode::deserialize(&checkpoint).unwrap();
    let mut restored = World::restore(state, Some(2)).unwrap();
    restored.step_many(495).unwrap();
    assert_same(
        &restored,
        &one,
        "restored run against the straight run at step 1000",
    );
}
