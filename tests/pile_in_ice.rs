//! A vertical cylinder (pile) driven at 1 m/s through open-drift floes (issue 4): the mean
//! surge load opposes the motion, the mean sway load is small against it, and the load grows
//! with ice thickness and with concentration. Qualitative checks against the physics of
//! broken-ice loads (more ice mass and more contacts per metre of travel give more load).

use dilateddem::contact::Material;
use dilateddem::dynamics::BodyKind;
use dilateddem::geometry::triangle_mesh::cylinder;
use dilateddem::geometry::{floe_prism_core, DilatedShape};
use dilateddem::hydro::Water;
use dilateddem::{World, WorldSettings};
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// Mean (Fx, Fy) on a 2 m pile moving 3 m in +x through square floes of side 1.2 m and
/// thickness `h` at area fraction `concentration`.
fn mean_load(h: f64, concentration: f64) -> (f64, f64) {
    let settings = WorldSettings {
        threads: 1,
        water: Some(Water::default()),
        ..WorldSettings::default()
    };
    let mut w = World::new(settings).unwrap();
    let ice = w.add_material(Material::sea_ice()).unwrap();
    let steel = w.add_material(Material::steel()).unwrap();
    let mesh = cylinder(2.0, -3.0, 2.0, 24).unwrap();
    let speed = 1.0;
    let pile = w
        .add_structure(
            "pile",
            &mesh,
            0.02,
            steel,
            Point3::new(-2.0, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::new(speed, 0.0, 0.0),
            Vector3::zeros(),
        )
        .unwrap();
    let side = 1.2;
    let spacing = side / concentration.sqrt();
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let r = 0.04;
    let draft = 920.0 / 1025.0 * h;
    let (nx, ny) = ((8.0 / spacing) as i32, (7.0 / spacing) as i32);
    for i in 0..nx {
        for j in 0..ny {
            let c = [
                0.5 + i as f64 * spacing,
                (j as f64 - 0.5 * (ny - 1) as f64) * spacing,
            ];
            let jitter = 0.3 * (spacing - side);
            let (x, y) = (c[0] + jitter * random(), c[1] + jitter * random());
            let half = side / 2.0;
            let planform = [
                [x - half, y - half],
                [x + half, y - half],
                [x + half, y + half],
                [x - half, y + half],
            ];
            let (shape, centroid) =
                DilatedShape::new(floe_prism_core(&planform, h, r).unwrap(), r).unwrap();
            let s = w.add_shape(shape);
            w.add_body(
                s,
                ice,
                BodyKind::Dynamic,
                920.0,
                Point3::new(centroid.x, centroid.y, h / 2.0 - draft),
                UnitQuaternion::identity(),
            )
            .unwrap();
        }
    }
    let duration = 3.0 / speed;
    while w.time() < duration {
        w.step().unwrap();
    }
    let sample = w.take_structure_load(pile).unwrap();
    (sample.force.x, sample.force.y)
}

#[test]
fn a_pile_moving_through_open_drift_ice_feels_a_load_against_its_motion() {
    let base = mean_load(0.5, 0.4);
    let thick = mean_load(1.0, 0.4);
    let dense = mean_load(0.5, 0.7);
    eprintln!("mean (Fx, Fy): h 0.5 c 0.4 {base:?}; h 1.0 {thick:?}; c 0.7 {dense:?}");
    for (fx, fy) in [base, thick, dense] {
        assert!(fx < 0.0, "mean Fx {fx} N does not oppose the motion");
        assert!(
            fy.abs() < 0.3 * fx.abs(),
            "mean |Fy| {fy} N not small against |Fx| {fx} N"
        );
    }
    assert!(
        thick.0.abs() > base.0.abs(),
        "thicker ice: {} N vs {} N",
        thick.0,
        base.0
    );
    assert!(
        dense.0.abs() > base.0.abs(),
        "denser ice: {} N vs {} N",
        dense.0,
        base.0
    );
}
