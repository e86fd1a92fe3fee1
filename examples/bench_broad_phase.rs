//! Micro-benchmark of the broad phase: `cargo run --release --example bench_broad_phase`.
//!
//! Dense single layer of floes of ~2 m radius, centres on a jittered square grid with spacing
//! 2·radius, skin 0.2 m; optionally one 50 m structure in the middle. Prints the pairs found and
//! the time per call (best and median of repeated calls on a warm `BroadPhase`), and the time
//! of one `skin_exceeded` check over all floes.

use std::hint::black_box;
use std::time::Instant;

use dilateddem::collision::broad_phase::{skin_exceeded, BroadPhase};
use nalgebra::Point3;

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

fn layer(n: usize, structure: bool) -> (Vec<Point3<f64>>, Vec<f64>) {
    let mut rng = Rng(0x1234_5678_9ABC_DEF1);
    let radius = 2.0;
    let spacing = 2.0 * radius;
    let side = (n as f64).sqrt().ceil() as usize;
    let mut centres = Vec::with_capacity(n + 1);
    let mut radii = Vec::with_capacity(n + 1);
    for k in 0..n {
        let (a, b) = ((k % side) as f64, (k / side) as f64);
        centres.push(Point3::new(
            a * spacing + rng.range(-0.2, 0.2),
            b * spacing + rng.range(-0.2, 0.2),
            rng.range(-0.1, 0.1),
        ));
        radii.push(radius * rng.range(0.9, 1.1));
    }
    if structure {
        let mid = 0.5 * side as f64 * spacing;
        centres.push(Point3::new(mid, mid, -5.0));
        radii.push(50.0);
    }
    (centres, radii)
}

fn bench(n: usize, structure: bool, skin: f64) {
    let (centres, radii) = layer(n, structure);
    let mut bp = BroadPhase::new();
    let mut pairs = Vec::new();
    bp.find_pairs(&centres, &radii, skin, &mut pairs, |_, _| false);
    let calls = (2_000_000 / n).clamp(20, 2000);
    let mut times = Vec::with_capacity(calls);
    for _ in 0..calls {
        let t = Instant::now();
        bp.find_pairs(black_box(&centres), &radii, skin, &mut pairs, |_, _| false);
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    times.sort_by(f64::total_cmp);
    let (best, median) = (times[0], times[times.len() / 2]);
    let t = Instant::now();
    let mut exceeded = false;
    for _ in 0..calls {
        exceeded |= skin_exceeded(black_box(&centres), &centres, skin);
    }
    let check = t.elapsed().as_secs_f64() * 1e6 / calls as f64;
    assert!(!exceeded);
    println!(
        "{:>6} floes{:<12} skin {skin:.1} m: {:>6} pairs, {best:>8.1} µs/call best, {median:>8.1} µs median \
         ({:.0} ns/floe); skin_exceeded {check:.1} µs",
        n,
        if structure { " + structure" } else { "" },
        pairs.len(),
        median * 1e3 / n as f64,
    );
}

fn main() {
    for n in [1000, 10000] {
        bench(n, false, 0.2);
    }
    for n in [1000, 10000] {
        bench(n, true, 0.2);
    }
    bench(10000, false, 1.0);
}
