//! Micro-benchmark of `hydro::submerged`: `cargo run --release --example bench_submerged`.
//!
//! * Square floes 1.2 m × 1.2 m (thickness h, dilation radius r; ice 920 kg/m³, water
//!   1025 kg/m³) floating at their equilibrium draft, level and with small random tilts about
//!   x and y (up to ±0.01 rad, any heading) and a slow heave (±5 mm about the equilibrium):
//!   h = 0.3 m, r = 0.04 m (freeboard 0.031 m < r: the waterline cuts the rounded top rim),
//!   h = 0.5 m, r = 0.05 m (freeboard 0.051 m: rim dry) and h = 1 m, r = 0.05 m.
//! * A hexagonal floe (circumradius 5 m, thickness 1 m, r = 0.05 or 0.1 m) near its draft
//!   (centroid between −0.45 and −0.35 m: freeboard 0.05–0.15 m, the waterline near the
//!   rounded top rim) with random tilts (none, ±0.01 and ±0.05 rad; any heading).
//!
//! Prints ns per call (best of 20 passes over 4096 precomputed poses) and, for comparison,
//! the same for the fully submerged and the dry body. `ONLY=<substring>` runs the cases
//! whose label contains it, looping (for `perf record`).

use std::hint::black_box;
use std::time::Instant;

use dilateddem::geometry::{floe_prism_core, DilatedShape};
use dilateddem::hydro::submerged::{submerged, SubmergedGeometry};
use nalgebra::{Point3, UnitQuaternion};

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

type Pose = (Point3<f64>, UnitQuaternion<f64>);

fn time_per_call(geometry: &SubmergedGeometry, poses: &[Pose], passes: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..passes {
        let start = Instant::now();
        let mut sum = 0.0;
        for (p, q) in poses {
            let s = submerged(black_box(geometry), black_box(p), black_box(q));
            sum += s.volume + s.wetted_area + s.exposed_top_area + s.centre.z;
        }
        black_box(sum);
        best = best.min(start.elapsed().as_secs_f64() * 1e9 / poses.len() as f64);
    }
    best
}

/// Centroid height at which the level body floats (ice 920, water 1025), by bisection.
fn equilibrium(geometry: &SubmergedGeometry, half_height: f64) -> f64 {
    let target = geometry.volume() * 920.0 / 1025.0;
    let (mut lo, mut hi) = (-half_height, half_height);
    for _ in 0..100 {
        let z = 0.5 * (lo + hi);
        let v = submerged(
            geometry,
            &Point3::new(0.0, 0.0, z),
            &UnitQuaternion::identity(),
        )
        .volume;
        if v > target {
            lo = z;
        } else {
            hi = z;
        }
    }
    0.5 * (lo + hi)
}

/// Random poses: centroid height in `z`, tilts about x and y up to ±`tilt`, any heading.
fn poses(z: (f64, f64), tilt: f64) -> Vec<Pose> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    (0..4096)
        .map(|_| {
            (
                Point3::new(
                    rng.range(-50.0, 50.0),
                    rng.range(-50.0, 50.0),
                    rng.range(z.0, z.1),
                ),
                UnitQuaternion::from_euler_angles(
                    rng.range(-tilt, tilt),
                    rng.range(-tilt, tilt),
                    rng.range(-3.2, 3.2),
                ),
            )
        })
        .collect()
}

fn run(label: &str, geometry: &SubmergedGeometry, floating: &[Pose], only: &Option<String>) {
    if let Some(o) = only {
        if label.contains(o.as_str()) {
            for _ in 0..200 {
                time_per_call(geometry, floating, 1);
            }
        }
        return;
    }
    let moved = |z: f64| -> Vec<Pose> {
        floating
            .iter()
            .map(|(p, q)| (Point3::new(p.x, p.y, z), *q))
            .collect()
    };
    println!(
        "{label}: floating {:.0} ns/call, submerged {:.1} ns/call, dry {:.0} ns/call",
        time_per_call(geometry, floating, 20),
        time_per_call(geometry, &moved(-20.0), 20),
        time_per_call(geometry, &moved(20.0), 20)
    );
}

/// `DUMP=1`: prints the results for random poses of several shapes around their waterline
/// (to compare two builds).
fn dump() {
    let square = [[-0.6, -0.6], [0.6, -0.6], [0.6, 0.6], [-0.6, 0.6]];
    let hexagon: Vec<[f64; 2]> = (0..6)
        .map(|i| {
            let a = 0.3 + i as f64 * std::f64::consts::PI / 3.0;
            [5.0 * a.cos(), 5.0 * a.sin()]
        })
        .collect();
    let cases: [(&[[f64; 2]], f64, f64); 5] = [
        (&square, 0.3, 0.04),
        (&square, 0.5, 0.05),
        (&square, 1.0, 0.05),
        (&hexagon, 1.0, 0.1),
        (&square, 1.0, 0.3),
    ];
    for (planform, h, r) in cases {
        let core = floe_prism_core(planform, h, r).unwrap();
        let (shape, _) = DilatedShape::new(core, r).unwrap();
        let geometry = SubmergedGeometry::new(&shape);
        let z0 = equilibrium(&geometry, 0.5 * h);
        for (tilt, dz) in [
            (0.0, 0.0),
            (0.0, 0.5 * h),
            (0.01, 0.01),
            (0.1, 0.5 * h),
            (3.2, h),
        ] {
            for (p, q) in poses((z0 - dz, z0 + dz), tilt).iter().take(500) {
                let s = submerged(&geometry, p, q);
                println!(
                    "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
                    h,
                    s.volume,
                    s.centre.x,
                    s.centre.y,
                    s.centre.z,
                    s.wetted_area,
                    s.exposed_top_area,
                    geometry.volume()
                );
            }
        }
    }
}

fn main() {
    if std::env::var("DUMP").is_ok() {
        dump();
        return;
    }
    let only = std::env::var("ONLY").ok();
    let square = [[-0.6, -0.6], [0.6, -0.6], [0.6, 0.6], [-0.6, 0.6]];
    for (h, r) in [(0.3, 0.04), (0.5, 0.05), (1.0, 0.05)] {
        let core = floe_prism_core(&square, h, r).unwrap();
        let (shape, _) = DilatedShape::new(core, r).unwrap();
        let geometry = SubmergedGeometry::new(&shape);
        let z0 = equilibrium(&geometry, 0.5 * h);
        if only.is_none() {
            println!(
                "square floe 1.2 m, h = {h} m, r = {r} m: equilibrium centroid {z0:.4} m, \
                 freeboard {:.4} m",
                0.5 * h + z0
            );
        }
        let level = poses((z0, z0), 0.0);
        let tilted = poses((z0 - 0.005, z0 + 0.005), 0.01);
        run(
            &format!("square h {h} r {r} level at rest"),
            &geometry,
            &level,
            &only,
        );
        run(
            &format!("square h {h} r {r} tilt 0.01 heave 5 mm"),
            &geometry,
            &tilted,
            &only,
        );
    }

    let planform: Vec<[f64; 2]> = (0..6)
        .map(|i| {
            let a = i as f64 * std::f64::consts::PI / 3.0;
            [5.0 * a.cos(), 5.0 * a.sin()]
        })
        .collect();
    for r in [0.05, 0.1] {
        let core = floe_prism_core(&planform, 1.0, r).unwrap();
        let (shape, _) = DilatedShape::new(core, r).unwrap();
        let geometry = SubmergedGeometry::new(&shape);
        for tilt in [0.0, 0.01, 0.05] {
            let floating = poses((-0.45, -0.35), tilt);
            run(
                &format!("hexagonal floe 10 m x 1 m, r = {r} m, tilts up to {tilt} rad"),
                &geometry,
                &floating,
                &only,
            );
        }
    }
}
