//! Micro-benchmark of `hydro::submerged`: `cargo run --release --example bench_submerged`.
//!
//! A hexagonal floe (circumradius 5 m, thickness 1 m, dilation radius 0.05 or 0.1 m) floating
//! near its draft (centroid between −0.45 and −0.35 m, so freeboard 0.05–0.15 m: the
//! waterline runs near the rounded top rim) with random tilts about x and y (none, up to
//! ±0.01 and ±0.05 rad; any heading). Prints ns per call (best of 20 passes over 4096
//! precomputed poses) and, for comparison, the same for a fully submerged and a dry floe.

use std::hint::black_box;
use std::time::Instant;

use dilateddem::geometry::{floe_prism_core, DilatedShape};
use dilateddem::hydro::submerged::{submerged, SubmergedGeometry};
use nalgebra::{Point3, UnitQuaternion};

/// xorshift64*.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn time_per_call(
    geometry: &SubmergedGeometry,
    poses: &[(Point3<f64>, UnitQuaternion<f64>)],
) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..20 {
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

fn main() {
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
            let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
            let floating: Vec<_> = (0..4096)
                .map(|_| {
                    (
                        Point3::new(
                            rng.range(-50.0, 50.0),
                            rng.range(-50.0, 50.0),
                            rng.range(-0.45, -0.35),
                        ),
                        UnitQuaternion::from_euler_angles(
                            rng.range(-tilt, tilt),
                            rng.range(-tilt, tilt),
                            rng.range(-3.2, 3.2),
                        ),
                    )
                })
                .collect();
            let deep: Vec<_> = floating
                .iter()
                .map(|(p, q)| (Point3::new(p.x, p.y, -20.0), *q))
                .collect();
            let dry: Vec<_> = floating
                .iter()
                .map(|(p, q)| (Point3::new(p.x, p.y, 20.0), *q))
                .collect();
            if std::env::var("ONLY_DRY").is_ok() {
                for _ in 0..50 {
                    time_per_call(&geometry, &dry);
                }
                return;
            }
            println!(
            "hexagonal floe 10 m x 1 m, r = {r} m, tilts up to {tilt} rad: floating {:.0} ns/call, submerged {:.1} ns/call, dry {:.0} ns/call",
            time_per_call(&geometry, &floating),
            time_per_call(&geometry, &deep),
            time_per_call(&geometry, &dry)
        );
        }
    }
}
