//! Solver benchmark: `cargo run --release --example bench_solver [-- --quick]`.
//!
//! 1. Narrow phase: `contact_geometry` on pairs of random convex 6–8-sided floe prisms
//!    (planform ~2 m across, h = 0.5 m, r = 0.05 m) placed side by side in touching
//!    configurations (face-aligned or random yaw, overlap 0.2–2 mm) plus a share of near-miss
//!    pairs (gap 1–10 mm). World vertices are precomputed; only the geometry call is timed.
//! 2. Floe steps: a dense single layer of 1000 hexagonal-ish (6–8-sided) floes with gaps of
//!    1–2 cm on a kinematic floor under gravity, automatic time step, search interval 10;
//!    settle, then time steps with 1 and 2 threads, and check the runs agree bit for bit.
//!
//! Output lines are "name: value unit". `--narrow` / `--steps` run one part only;
//! `BENCH_TRACE=1` prints per-step contact counts and kinetic energy to stderr.

use std::hint::black_box;
use std::time::Instant;

use dilateddem::collision::{contact_geometry, BodyView, ContactMode};
use dilateddem::contact::Material;
use dilateddem::dynamics::BodyKind;
use dilateddem::geometry::{box_core, floe_prism_core, DilatedShape};
use dilateddem::{World, WorldSettings};
use nalgebra::{Point3, UnitQuaternion, Vector3};

const THICKNESS: f64 = 0.5;
const RADIUS: f64 = 0.05;
const DENSITY: f64 = 920.0;
const TAU: f64 = std::f64::consts::TAU;

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

const MODES: [ContactMode; 7] = [
    ContactMode::VertexVertex,
    ContactMode::VertexEdge,
    ContactMode::VertexFace,
    ContactMode::EdgeEdgeCrossed,
    ContactMode::EdgeEdgeParallel,
    ContactMode::EdgeFace,
    ContactMode::FaceFace,
];

fn mode_index(m: ContactMode) -> usize {
    MODES.iter().position(|&x| x == m).unwrap()
}

fn mode_name(m: ContactMode) -> &'static str {
    match m {
        ContactMode::VertexVertex => "vertex_vertex",
        ContactMode::VertexEdge => "vertex_edge",
        ContactMode::VertexFace => "vertex_face",
        ContactMode::EdgeEdgeCrossed => "edge_edge_crossed",
        ContactMode::EdgeEdgeParallel => "edge_edge_parallel",
        ContactMode::EdgeFace => "edge_face",
        ContactMode::FaceFace => "face_face",
    }
}

/// A random convex planform, counter-clockwise, ~2 m across: 6–8 points at jittered angles
/// around a circle of radius ~1 m with radius jitter. Retries until `floe_prism_core`
/// accepts it (convex, no vanishing edge).
fn random_planform(rng: &mut Rng) -> Vec<[f64; 2]> {
    loop {
        let n = 6 + rng.below(3);
        let step = TAU / n as f64;
        let phase = rng.range(0.0, TAU);
        let points: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = phase + step * (k as f64 + rng.range(-0.25, 0.25));
                let rad = rng.range(0.9, 1.1);
                [rad * a.cos(), rad * a.sin()]
            })
            .collect();
        if floe_prism_core(&points, THICKNESS, RADIUS).is_ok() {
            return points;
        }
    }
}

struct Floe {
    shape: DilatedShape,
    /// Outward unit normals of the planform edges (body frame, the planform's orientation).
    edge_normals: Vec<[f64; 2]>,
}

fn make_floe(planform: &[[f64; 2]]) -> (Floe, Vector3<f64>) {
    let core = floe_prism_core(planform, THICKNESS, RADIUS).expect("planform accepted before");
    let (shape, centroid) = DilatedShape::new(core, RADIUS).expect("dilated shape");
    let n = planform.len();
    let edge_normals = (0..n)
        .map(|k| {
            let (p, q) = (planform[k], planform[(k + 1) % n]);
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let l = ex.hypot(ey);
            [ey / l, -ex / l]
        })
        .collect();
    (
        Floe {
            shape,
            edge_normals,
        },
        centroid,
    )
}

fn world_vertices(
    shape: &DilatedShape,
    centre: &Point3<f64>,
    q: &UnitQuaternion<f64>,
) -> Vec<Point3<f64>> {
    shape
        .core
        .vertices
        .iter()
        .map(|v| centre + q * v.coords)
        .collect()
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Aligned,
    RandomYaw,
    Tilted,
    NearMiss,
}

struct Pair {
    a: usize,
    b: usize,
    va: Vec<Point3<f64>>,
    vb: Vec<Point3<f64>>,
    ca: Point3<f64>,
    cb: Point3<f64>,
    kind: Kind,
}

impl Pair {
    fn views<'a>(&'a self, floes: &'a [Floe]) -> (BodyView<'a>, BodyView<'a>) {
        (
            BodyView {
                core: &floes[self.a].shape.core,
                vertices: &self.va,
                radius: RADIUS,
                centre: self.ca,
            },
            BodyView {
                core: &floes[self.b].shape.core,
                vertices: &self.vb,
                radius: RADIUS,
                centre: self.cb,
            },
        )
    }
}

/// Places B along `u` (plus a lateral offset) from A so that the overlap is `target`
/// (target > 0) or the gap is −target (target < 0), by bisection on the distance.
#[allow(clippy::too_many_arguments)]
fn place_pair(
    floes: &[Floe],
    a: usize,
    b: usize,
    qa: UnitQuaternion<f64>,
    qb: UnitQuaternion<f64>,
    u: Vector3<f64>,
    lateral: Vector3<f64>,
    target: f64,
    kind: Kind,
) -> Pair {
    let ca = Point3::origin();
    let va = world_vertices(&floes[a].shape, &ca, &qa);
    let reach = floes[a].shape.bounding_radius + floes[b].shape.bounding_radius;
    let overlap_at = |s: f64| -> Option<f64> {
        let cb = ca + s * u + lateral;
        let vb = world_vertices(&floes[b].shape, &cb, &qb);
        let va_view = BodyView {
            core: &floes[a].shape.core,
            vertices: &va,
            radius: RADIUS,
            centre: ca,
        };
        let vb_view = BodyView {
            core: &floes[b].shape.core,
            vertices: &vb,
            radius: RADIUS,
            centre: cb,
        };
        contact_geometry(&va_view, &vb_view).map(|g| g.overlap)
    };
    let level = target.max(0.0);
    // Overlap ≥ level at lo, < level (or none) at hi.
    let (mut lo, mut hi) = (0.0, reach);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if overlap_at(mid).is_some_and(|d| d >= level) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = if target > 0.0 { lo } else { hi - target };
    let cb = ca + s * u + lateral;
    let vb = world_vertices(&floes[b].shape, &cb, &qb);
    Pair {
        a,
        b,
        va,
        vb,
        ca,
        cb,
        kind,
    }
}

fn yaw(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

/// Selects a class of pairs for timing.
type PairFilter = dyn Fn(&Pair) -> bool;

fn bench_narrow_phase(quick: bool) {
    println!("== narrow phase (contact_geometry) ==");
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let shapes = 200;
    let floes: Vec<Floe> = (0..shapes)
        .map(|_| make_floe(&random_planform(&mut rng)).0)
        .collect();
    let npairs = 3000;
    let mut pairs = Vec::with_capacity(npairs);
    for i in 0..npairs {
        let a = rng.below(shapes);
        let b = rng.below(shapes);
        // 40 % face-aligned, 20 % random yaw, 20 % random yaw and tilt (up to 0.1 rad about
        // a horizontal axis, like rafting), 20 % near misses (random yaw, half tilted).
        let kind = match i % 10 {
            0..=3 => Kind::Aligned,
            4 | 5 => Kind::RandomYaw,
            6 | 7 => Kind::Tilted,
            _ => Kind::NearMiss,
        };
        let near_miss = kind == Kind::NearMiss;
        let tilted = kind == Kind::Tilted || (near_miss && i % 2 == 0);
        let mut qa = yaw(rng.range(0.0, TAU));
        let (mut qb, u) = if kind == Kind::Aligned {
            // A side face of B facing a side face of A, nearly parallel (tilt 0–2 mrad).
            let na = floes[a].edge_normals[rng.below(floes[a].edge_normals.len())];
            let nb = floes[b].edge_normals[rng.below(floes[b].edge_normals.len())];
            let u = qa * Vector3::new(na[0], na[1], 0.0);
            let want = (-u.y).atan2(-u.x);
            let have = nb[1].atan2(nb[0]);
            (yaw(want - have + rng.range(-2e-3, 2e-3)), u)
        } else {
            let phi = rng.range(0.0, TAU);
            (
                yaw(rng.range(0.0, TAU)),
                Vector3::new(phi.cos(), phi.sin(), 0.0),
            )
        };
        if tilted {
            for q in [&mut qa, &mut qb] {
                let psi = rng.range(0.0, TAU);
                let axis = nalgebra::Unit::new_normalize(Vector3::new(psi.cos(), psi.sin(), 0.0));
                *q = UnitQuaternion::from_axis_angle(&axis, rng.range(0.0, 0.1)) * *q;
            }
        }
        let side = Vector3::new(-u.y, u.x, 0.0);
        let lateral = rng.range(-0.3, 0.3) * side + Vector3::new(0.0, 0.0, rng.range(-0.02, 0.02));
        let target = if near_miss {
            -rng.range(1e-3, 1e-2)
        } else {
            rng.range(2e-4, 2e-3)
        };
        pairs.push(place_pair(&floes, a, b, qa, qb, u, lateral, target, kind));
    }

    // Classify once.
    let mut hist = [0usize; 7];
    let mut hist_aligned = [0usize; 7];
    let mut hist_random = [0usize; 7];
    let mut hist_tilted = [0usize; 7];
    let mut touching = 0;
    let mut near_miss_touching = 0;
    let mut touching_not_near = 0;
    let mut max_overlap_err: f64 = 0.0;
    for p in &pairs {
        let (va, vb) = p.views(&floes);
        if let Some(g) = contact_geometry(&va, &vb) {
            touching += 1;
            let m = mode_index(g.mode);
            hist[m] += 1;
            match p.kind {
                Kind::Aligned => hist_aligned[m] += 1,
                Kind::RandomYaw => hist_random[m] += 1,
                Kind::Tilted => hist_tilted[m] += 1,
                Kind::NearMiss => near_miss_touching += 1,
            }
            if p.kind != Kind::NearMiss {
                touching_not_near += 1;
            }
            if !(g.overlap.is_finite()
                && g.normal.iter().all(|x| x.is_finite())
                && g.point.iter().all(|x| x.is_finite()))
            {
                println!(
                    "warning: non-finite contact geometry for pair a={} b={}",
                    p.a, p.b
                );
            }
            max_overlap_err = max_overlap_err.max(g.overlap);
        }
    }
    let n = pairs.len();
    println!("pairs: {n}");
    println!("distinct_shapes: {shapes}");
    println!(
        "near_miss_share: {:.1} %",
        100.0 * pairs.iter().filter(|p| p.kind == Kind::NearMiss).count() as f64 / n as f64
    );
    println!(
        "pairs_in_contact_share: {:.1} %",
        100.0 * touching as f64 / n as f64
    );
    println!(
        "touching_pairs_in_contact: {touching_not_near} of {} ",
        pairs.iter().filter(|p| p.kind != Kind::NearMiss).count()
    );
    println!("near_miss_pairs_in_contact: {near_miss_touching} (expected 0)");
    println!("max_overlap: {:.3} mm", 1e3 * max_overlap_err);
    for (k, m) in MODES.iter().enumerate() {
        println!(
            "mode_{}: {} pairs ({:.1} % of contacts; aligned {}, random_yaw {}, tilted {})",
            mode_name(*m),
            hist[k],
            100.0 * hist[k] as f64 / touching.max(1) as f64,
            hist_aligned[k],
            hist_random[k],
            hist_tilted[k]
        );
    }

    // Timing: repeated passes over the pairs of a class; median and best pass.
    let time_pass = |subset: &dyn Fn(&Pair) -> bool| -> (f64, usize) {
        let t = Instant::now();
        let mut count = 0;
        for p in pairs.iter().filter(|p| subset(p)) {
            let (va, vb) = p.views(&floes);
            black_box(contact_geometry(black_box(&va), black_box(&vb)));
            count += 1;
        }
        (t.elapsed().as_secs_f64(), count)
    };
    let passes = if quick { 30 } else { 150 };
    let classes: [(&str, &PairFilter); 6] = [
        ("all", &|_| true),
        ("touching", &|p| p.kind != Kind::NearMiss),
        ("aligned", &|p| p.kind == Kind::Aligned),
        ("random_yaw", &|p| p.kind == Kind::RandomYaw),
        ("tilted", &|p| p.kind == Kind::Tilted),
        ("near_miss", &|p| p.kind == Kind::NearMiss),
    ];
    for (label, subset) in classes {
        let _ = time_pass(subset); // warm-up
        let reps = if label == "all" { passes } else { passes / 3 };
        let mut per_eval = Vec::with_capacity(reps);
        let mut evals = 0;
        for _ in 0..reps {
            let (t, c) = time_pass(subset);
            per_eval.push(t / c as f64);
            evals += c;
        }
        per_eval.sort_by(f64::total_cmp);
        let median = per_eval[per_eval.len() / 2];
        println!("narrow_phase_{label}_evaluations: {evals}");
        println!(
            "narrow_phase_{label}_rate: {:.3e} evaluations/s (median pass)",
            1.0 / median
        );
        println!(
            "narrow_phase_{label}_median: {:.0} ns/evaluation",
            1e9 * median
        );
        println!(
            "narrow_phase_{label}_best_pass: {:.0} ns/evaluation",
            1e9 * per_eval[0]
        );
    }
}

/// Pointy-top hexagon of inradius `inradius` centred at the origin, with `chamfers` of its
/// corners cut (6–8 sides) and a small radial jitter of the vertices.
fn hex_planform(rng: &mut Rng, inradius: f64, chamfers: usize, jitter: f64) -> Vec<[f64; 2]> {
    let circ = inradius * 2.0 / 3f64.sqrt();
    let corners: Vec<[f64; 2]> = (0..6)
        .map(|k| {
            let a = TAU / 12.0 + TAU * k as f64 / 6.0;
            let rad = circ - rng.range(0.0, jitter);
            [rad * a.cos(), rad * a.sin()]
        })
        .collect();
    let first = rng.below(6);
    let cut: Vec<usize> = (0..chamfers).map(|k| (first + 2 * k) % 6).collect();
    let mut out = Vec::with_capacity(8);
    for k in 0..6 {
        let p = corners[k];
        if cut.contains(&k) {
            let c = rng.range(0.1, 0.25);
            for nb in [corners[(k + 5) % 6], corners[(k + 1) % 6]] {
                let (dx, dy) = (nb[0] - p[0], nb[1] - p[1]);
                let l = dx.hypot(dy);
                out.push([p[0] + c * dx / l, p[1] + c * dy / l]);
            }
        } else {
            out.push(p);
        }
    }
    out
}

struct Layer {
    world: World,
    floes: usize,
    min_gap_design: f64,
}

/// Floes on a hexagonal grid (across flats 2 m, gaps `gap` m between neighbours, negative
/// for overlap) on a kinematic floor; `jitter` adds 1 mm position and 2 mm vertex jitter.
fn build_layer(floes: usize, threads: usize, gap: (f64, f64), jitter: bool, sea: Sea) -> Layer {
    let settings = WorldSettings {
        threads,
        gravity: if sea == Sea::Space {
            Vector3::zeros()
        } else {
            Vector3::new(0.0, 0.0, -9.81)
        },
        water: (sea == Sea::Water).then(dilateddem::hydro::Water::default),
        ..WorldSettings::default()
    };
    let mut world = World::new(settings).unwrap();
    let ice = world.add_material(Material::sea_ice()).unwrap();
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    let a = 1.0; // inradius of the cell
    let cols = (floes as f64).sqrt().ceil() as usize;
    let rows = floes.div_ceil(cols);
    let width = cols as f64 * 2.0 * a + a;
    let height = rows as f64 * 1.5 * a * 2.0 / 3f64.sqrt() + a;
    // Floor first: body 0, top at z = 0 (far below the floes when they float).
    let floor_depth = if sea == Sea::Floor { 0.0 } else { 50.0 };
    let floor_size = Vector3::new(width + 6.0, height + 6.0, 1.0);
    let (floor, _) = DilatedShape::new(box_core(floor_size, RADIUS).unwrap(), RADIUS).unwrap();
    let fs = world.add_shape(floor);
    world
        .add_body(
            fs,
            ice,
            BodyKind::Kinematic,
            DENSITY,
            Point3::new(0.5 * width - a, 0.5 * height - a, -0.5 - floor_depth),
            UnitQuaternion::identity(),
        )
        .unwrap();
    let circ = a * 2.0 / 3f64.sqrt();
    let (pos_jitter, vert_jitter) = if jitter { (1e-3, 2e-3) } else { (0.0, 0.0) };
    let (gap_lo, gap_hi) = gap;
    for k in 0..floes {
        let (i, j) = (k % cols, k / cols);
        let cx = i as f64 * 2.0 * a
            + if j % 2 == 1 { a } else { 0.0 }
            + rng.range(-pos_jitter, pos_jitter);
        let cy = j as f64 * 1.5 * circ + rng.range(-pos_jitter, pos_jitter);
        let inset = 0.5 * rng.range(gap_lo, gap_hi);
        let chamfers = rng.below(3);
        let planform = hex_planform(&mut rng, a - inset, chamfers, vert_jitter);
        let (floe, centroid) = make_floe(&planform);
        let s = world.add_shape(floe.shape);
        // Bottom just touching the floor top (zero overlap), or floating near its draft.
        let z = match sea {
            Sea::Water => 0.5 * THICKNESS - DENSITY / 1025.0 * THICKNESS,
            _ => 0.5 * THICKNESS,
        };
        world
            .add_body(
                s,
                ice,
                BodyKind::Dynamic,
                DENSITY,
                Point3::new(cx + centroid.x, cy + centroid.y, z + centroid.z),
                UnitQuaternion::identity(),
            )
            .unwrap();
    }
    let min_gap_design = gap_lo - 2.0 * vert_jitter - 2.0 * pos_jitter * 2f64.sqrt();
    Layer {
        world,
        floes,
        min_gap_design,
    }
}

/// What holds the layer up.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Sea {
    /// A kinematic floor under gravity (no water).
    Floor,
    /// Water (buoyancy, drag, added mass); the floor is far below.
    Water,
    /// Neither gravity nor water: integration and search only, the baseline for the hydro cost.
    Space,
}

struct RunStats {
    wall: f64,
    steps: u64,
    contacts_floor: f64,
    contacts_floe: f64,
    candidates: f64,
    searches: u64,
    error: Option<String>,
}

fn run_steps(world: &mut World, steps: u64) -> RunStats {
    let searches0 = world.searches();
    let (mut wall, mut done) = (0.0, 0);
    let (mut floor, mut floe, mut cand) = (0usize, 0usize, 0usize);
    let mut error = None;
    for _ in 0..steps {
        let t = Instant::now();
        let r = world.step();
        wall += t.elapsed().as_secs_f64();
        if let Err(e) = r {
            error = Some(format!("{e}"));
            break;
        }
        done += 1;
        cand += world.contacts().len();
        if std::env::var_os("BENCH_TRACE").is_some() {
            let f = world
                .contacts()
                .iter()
                .filter(|c| c.a == 0 && c.mode.is_some())
                .count();
            let o = world
                .contacts()
                .iter()
                .filter(|c| c.a != 0 && c.mode.is_some())
                .count();
            eprintln!(
                "trace step {} floor {f} floe {o} ke {:.3e}",
                world.steps(),
                world.kinetic_energy()
            );
        }
        for c in world.contacts().iter().filter(|c| c.mode.is_some()) {
            if c.a == 0 {
                floor += 1;
            } else {
                floe += 1;
            }
        }
    }
    let d = done.max(1) as f64;
    RunStats {
        wall,
        steps: done,
        contacts_floor: floor as f64 / d,
        contacts_floe: floe as f64 / d,
        candidates: cand as f64 / d,
        searches: world.searches() - searches0,
        error,
    }
}

fn health(world: &World, label: &str) {
    let dynamic: Vec<_> = world
        .bodies()
        .iter()
        .filter(|b| b.kind == BodyKind::Dynamic)
        .collect();
    let vmax = dynamic
        .iter()
        .map(|b| b.velocity.norm())
        .fold(0.0, f64::max);
    let wmax = dynamic
        .iter()
        .map(|b| b.angular_velocity.norm())
        .fold(0.0, f64::max);
    let zmin = dynamic
        .iter()
        .map(|b| b.position.z)
        .fold(f64::INFINITY, f64::min);
    let zmax = dynamic
        .iter()
        .map(|b| b.position.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let tilt = dynamic
        .iter()
        .map(|b| (b.orientation * Vector3::z()).z.clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    let finite = dynamic.iter().all(|b| {
        b.position
            .coords
            .iter()
            .chain(b.velocity.iter())
            .chain(b.angular_velocity.iter())
            .all(|x| x.is_finite())
    });
    let mut modes = [0usize; 7];
    let mut max_overlap: f64 = 0.0;
    for c in world.contacts() {
        if let Some(m) = c.mode {
            modes[mode_index(m)] += 1;
            max_overlap = max_overlap.max(c.overlap);
        }
    }
    // Floes resting on the floor should all touch it.
    let floor_touching: std::collections::HashSet<u32> = world
        .contacts()
        .iter()
        .filter(|c| c.a == 0 && c.mode.is_some())
        .map(|c| c.b)
        .collect();
    let floor_candidates: std::collections::HashSet<u32> = world
        .contacts()
        .iter()
        .filter(|c| c.a == 0)
        .map(|c| c.b)
        .collect();
    let off_floor: Vec<u32> = (1..world.bodies().len() as u32)
        .filter(|i| !floor_touching.contains(i))
        .collect();
    println!(
        "{label}_floes_without_floor_contact: {} (of which not even a candidate pair: {})",
        off_floor.len(),
        off_floor
            .iter()
            .filter(|i| !floor_candidates.contains(i))
            .count()
    );
    if let Some(&i) = off_floor.first() {
        let (floor, floe) = (&world.bodies()[0], &world.bodies()[i as usize]);
        let (sf, sb) = (
            &world.shapes()[floor.shape as usize],
            &world.shapes()[floe.shape as usize],
        );
        let vf = world_vertices(sf, &floor.position, &floor.orientation);
        let vb = world_vertices(sb, &floe.position, &floe.orientation);
        let g = contact_geometry(
            &BodyView {
                core: &sf.core,
                vertices: &vf,
                radius: sf.dilation_radius,
                centre: floor.position,
            },
            &BodyView {
                core: &sb.core,
                vertices: &vb,
                radius: sb.dilation_radius,
                centre: floe.position,
            },
        );
        let zmin = vb.iter().map(|v| v.z).fold(f64::INFINITY, f64::min) - sb.dilation_radius;
        println!(
            "{label}_first_off_floor_floe: body {i} centre_z {:.6} m bottom_z {:.6} m, direct contact_geometry with floor: {:?}",
            floe.position.z,
            zmin,
            g.map(|g| (g.mode, g.overlap))
        );
    }
    println!("{label}_all_finite: {finite}");
    println!("{label}_max_speed: {vmax:.3e} m/s");
    println!("{label}_max_angular_speed: {wmax:.3e} rad/s");
    println!("{label}_centre_z_range: {zmin:.6} .. {zmax:.6} m");
    println!("{label}_max_tilt: {:.3e} rad", tilt);
    println!("{label}_kinetic_energy: {:.3e} J", world.kinetic_energy());
    println!("{label}_max_overlap: {:.4} mm", 1e3 * max_overlap);
    let hist: Vec<String> = MODES
        .iter()
        .zip(modes)
        .filter(|(_, n)| *n > 0)
        .map(|(m, n)| format!("{}={n}", mode_name(*m)))
        .collect();
    println!("{label}_contact_modes: {}", hist.join(" "));
}

fn bench_floe_steps(quick: bool, variant: &str) {
    let sea = match variant {
        "floating" => Sea::Water,
        "space" => Sea::Space,
        _ => Sea::Floor,
    };
    let (gap, jitter, settle, steps) = match variant {
        // Gaps of 1–2 cm: only the floor contacts are active.
        "gapped" | "floating" | "space" => (
            (0.01, 0.02),
            true,
            if quick { 100 } else { 200 },
            if quick { 200 } else { 1000 },
        ),
        // Neighbours overlapping by 0–0.2 mm at the start: floe–floe contacts too (the
        // overlaps push the floes apart, so the floe–floe contacts thin out over the run).
        _ => (
            (-2e-4, 0.0),
            false,
            if quick { 50 } else { 100 },
            if quick { 100 } else { 300 },
        ),
    };
    println!("== floe steps, {variant} layer ==");
    let floes = 1000;
    let mut finals = Vec::new();
    for threads in [1, 2] {
        let t_build = Instant::now();
        let Layer {
            mut world,
            floes,
            min_gap_design,
        } = build_layer(floes, threads, gap, jitter, sea);
        let build = t_build.elapsed().as_secs_f64();
        let p = format!("{variant}_t{threads}");
        if threads == 1 {
            println!(
                "{variant}_gap_range: {:.1} .. {:.1} mm",
                1e3 * gap.0,
                1e3 * gap.1
            );
            println!("{variant}_floes: {floes}");
            println!("{variant}_design_min_gap: {:.1} mm", 1e3 * min_gap_design);
            println!("{variant}_time_step: {:.4e} s", world.time_step());
            println!(
                "{variant}_critical_time_step: {:.4e} s",
                world.critical_time_step()
            );
            println!("{variant}_skin: {:.4e} m", world.skin());
            println!(
                "{variant}_search_interval: {} steps",
                world.settings().search_interval
            );
        }
        println!("{p}_threads: {}", world.threads());
        println!("{p}_build_time: {build:.3} s");
        let s = run_steps(&mut world, settle);
        println!("{p}_settle_steps: {} steps", s.steps);
        println!("{p}_settle_wall: {:.3} s", s.wall);
        if let Some(e) = &s.error {
            println!("{p}_settle_error: {e}");
            health(&world, &p);
            continue;
        }
        let r = run_steps(&mut world, steps);
        let dt = world.time_step();
        println!("{p}_steps: {} steps", r.steps);
        println!("{p}_wall: {:.3} s", r.wall);
        println!(
            "{p}_floe_steps_rate: {:.4e} floe-steps/s",
            floes as f64 * r.steps as f64 / r.wall
        );
        println!(
            "{p}_step_time: {:.3} ms/step",
            1e3 * r.wall / r.steps.max(1) as f64
        );
        println!("{p}_candidate_pairs: {:.1} per step", r.candidates);
        println!(
            "{p}_contacts_in_contact: {:.1} per step",
            r.contacts_floor + r.contacts_floe
        );
        println!("{p}_contacts_floor: {:.1} per step", r.contacts_floor);
        println!("{p}_contacts_floe_floe: {:.1} per step", r.contacts_floe);
        println!(
            "{p}_neighbour_searches: {} searches (total {})",
            r.searches,
            world.searches()
        );
        println!("{p}_simulated: {:.4e} s", r.steps as f64 * dt);
        println!(
            "{p}_real_time_factor: {:.4e} simulated s/wall s",
            r.steps as f64 * dt / r.wall
        );
        if let Some(e) = &r.error {
            println!("{p}_error: {e}");
        }
        health(&world, &p);
        finals.push(world.snapshot().bodies);
    }
    if finals.len() == 2 {
        let identical = finals[0].iter().zip(&finals[1]).all(|(a, b)| {
            a.position == b.position
                && a.velocity == b.velocity
                && a.orientation == b.orientation
                && a.angular_velocity == b.angular_velocity
        });
        println!("{variant}_threads_1_vs_2_bit_identical: {identical}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let narrow_only = args.iter().any(|a| a == "--narrow");
    let steps_only = args.iter().any(|a| a == "--steps");
    println!("mode: {}", if quick { "quick" } else { "full" });
    let t = Instant::now();
    if !steps_only {
        bench_narrow_phase(quick);
    }
    if !narrow_only {
        bench_floe_steps(quick, "gapped");
        bench_floe_steps(quick, "touching");
        // Hydrodynamics per floe-step: floating (water) against the same layer in space.
        bench_floe_steps(quick, "floating");
        bench_floe_steps(quick, "space");
    }
    println!("total_wall: {:.2} s", t.elapsed().as_secs_f64());
}
