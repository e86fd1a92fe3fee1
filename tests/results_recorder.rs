//! The results recorder (`dilateddem::output::Recorder`, shared by `dilateddem run` and the
//! FMU's `output.directory`): it adds up the per-step load pieces into samples. Each sample
//! must equal the mean load over its sampling interval taken in one piece from the
//! structure's impulse accumulator, and must be written at the sampling times, also when the
//! solver step does not divide the sampling interval and when the last step is shortened.

use std::path::{Path, PathBuf};

use dilateddem::output::Recorder;
use dilateddem::scenario::{Scenario, Simulation};
use nalgebra::{Point3, UnitQuaternion, Vector3};

fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("recorder-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The FMU's default scenario (30 floes, a 2 m pile, time step 1e-4 s, 100 Hz sampling),
/// the pile driven into the floes at 1 m/s.
fn driven_pile(time_step: f64) -> Simulation {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/resources/default.toml");
    let overrides = [format!("simulation.time_step={time_step:?}")];
    let mut sim = Scenario::load(&path, &overrides)
        .and_then(|s| s.build(Some(1)))
        .expect("default scenario");
    sim.world
        .set_structure_motion(
            0,
            Point3::new(1.5, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::zeros(),
        )
        .expect("motion");
    let _ = sim.world.take_structure_load(0);
    sim
}

fn loads_csv(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("loads.csv")).expect("loads.csv");
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect()
}

/// Steps `recorded` with the recorder, taking the load every step, and `reference` (the
/// same world) taking it once per sampling interval; compares the rows.
fn compare(name: &str, time_step: f64, duration: f64) {
    let mut recorded = driven_pile(time_step);
    let mut reference = driven_pile(time_step);
    let dir = temp_dir(name);
    let mut recorder = Recorder::create(&dir, &recorded, Some(duration)).expect("create");
    let fs = recorded.sampling_frequency;
    let mut expected = Vec::new();
    let mut next_sample = 1u64;
    let dt = recorded.world.time_step();
    while recorded.world.time() < duration - 1e-9 {
        let step = dt.min(duration - recorded.world.time());
        recorded.world.step_by(step).expect("step");
        reference.world.step_by(step).expect("step");
        let piece = recorded.world.take_structure_load(0).expect("pile");
        recorder
            .record_step(&recorded.world, &[piece])
            .expect("record");
        let t = reference.world.time();
        if t >= next_sample as f64 / fs - 0.5 * dt {
            let s = reference.world.take_structure_load(0).expect("pile");
            expected.push((next_sample as f64 / fs, s));
            next_sample += 1;
        }
    }
    let info = recorder.finish(&recorded.world, true).expect("finish");
    assert!(info.complete);
    let rows = loads_csv(&dir);
    assert_eq!(
        rows.len(),
        (duration * fs).round() as usize,
        "{name}: one row per 1/fs"
    );
    assert_eq!(rows.len(), expected.len());
    let mut loaded = 0;
    for (row, (time, s)) in rows.iter().zip(&expected) {
        assert!(
            (row[0] - time).abs() < 1e-12,
            "{name}: sample time {} vs {time}",
            row[0]
        );
        let want = [
            s.force.x, s.force.y, s.force.z, s.moment.x, s.moment.y, s.moment.z,
        ];
        for (got, want) in row[1..].iter().zip(want) {
            // The pieces are means × durations added up again: rounding only.
            assert!(
                (got - want).abs() <= 1e-9 * want.abs() + 1e-9,
                "{name} at t = {time}: {got} vs {want}"
            );
        }
        loaded += usize::from(s.force.x != 0.0);
    }
    assert!(
        loaded >= 5,
        "{name}: the compared samples carry ice loads ({loaded})"
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    assert!(summary.contains("\"complete\": true"));
    assert!(dir.join("floes.csv").is_file());
}

#[test]
fn samples_equal_interval_means_when_the_step_divides_the_interval() {
    compare("dividing", 1.0e-4, 0.4);
}

#[test]
fn samples_equal_interval_means_when_it_does_not() {
    // 1/fs = 0.01 s is 32.26 steps of 3.1e-4 s: samples fall inside steps.
    compare("not-dividing", 3.1e-4, 0.4);
}
