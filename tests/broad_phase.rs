//! Broad phase against brute force, edge cases, allocation-free reuse and the skin criterion.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use dilateddem::collision::broad_phase::{skin_exceeded, BroadPhase};
use nalgebra::{Point3, Vector3};

/// Counts allocations per thread, to check that a warm broad phase allocates nothing.
struct CountingAlloc;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_allocation() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_allocation();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// xorshift64* — tiny deterministic generator.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn valid(c: &Point3<f64>, r: f64) -> bool {
    c.x.is_finite() && c.y.is_finite() && c.z.is_finite() && r.is_finite() && r >= 0.0
}

/// The documented criterion, O(n²).
fn brute_force(
    centres: &[Point3<f64>],
    radii: &[f64],
    skin: f64,
    skip: impl Fn(u32, u32) -> bool,
) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..centres.len() {
        if !valid(&centres[i], radii[i]) {
            continue;
        }
        for j in i + 1..centres.len() {
            if !valid(&centres[j], radii[j]) {
                continue;
            }
            let (a, b) = (centres[i], centres[j]);
            let (dx, dy, dz) = (a.x - b.x, a.y - b.y, a.z - b.z);
            let s = radii[i] + radii[j] + skin;
            if s > 0.0 && dx * dx + dy * dy + dz * dz < s * s && !skip(i as u32, j as u32) {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

fn find(centres: &[Point3<f64>], radii: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let mut pairs = vec![(7, 3)]; // must be cleared
    BroadPhase::new().find_pairs(centres, radii, skin, &mut pairs, |_, _| false);
    pairs
}

fn assert_same(centres: &[Point3<f64>], radii: &[f64], skin: f64) -> usize {
    let got = find(centres, radii, skin);
    let want = brute_force(centres, radii, skin, |_, _| false);
    assert!(got.windows(2).all(|w| w[0] < w[1]), "not strictly sorted");
    assert_eq!(got.len(), want.len(), "pair count, skin {skin}");
    assert_eq!(got, want, "pair lists differ, skin {skin}");
    got.len()
}

/// 2000 floes with radii 0.5–3 m in a 200 m × 200 m area, z small, plus one 30 m body.
fn floe_field(seed: u64) -> (Vec<Point3<f64>>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for _ in 0..2000 {
        centres.push(Point3::new(
            rng.range(0.0, 200.0),
            rng.range(0.0, 200.0),
            rng.range(-0.3, 0.3),
        ));
        radii.push(rng.range(0.5, 3.0));
    }
    centres.insert(1234, Point3::new(90.0, 110.0, -2.0));
    radii.insert(1234, 30.0);
    (centres, radii)
}

#[test]
fn matches_brute_force_on_floe_field_with_structure() {
    for seed in 1..=3 {
        let (centres, radii) = floe_field(seed);
        for skin in [0.0, 0.1, 1.0] {
            let n = assert_same(&centres, &radii, skin);
            assert!(n > 500, "too few pairs ({n}) for a meaningful test");
        }
    }
}

#[test]
fn structure_pairs_are_found() {
    let (centres, radii) = floe_field(1);
    let pairs = find(&centres, &radii, 0.1);
    let with_structure = pairs.iter().filter(|p| p.0 == 1234 || p.1 == 1234).count();
    assert!(with_structure > 50, "{with_structure}");
}

#[test]
fn skip_pair_is_applied() {
    let (centres, radii) = floe_field(4);
    let skip = |i: u32, j: u32| {
        assert!(i < j);
        (i.is_multiple_of(3) && j.is_multiple_of(3)) || i == 1234 || j == 1234
    };
    let mut pairs = Vec::new();
    BroadPhase::new().find_pairs(&centres, &radii, 0.5, &mut pairs, skip);
    assert_eq!(pairs, brute_force(&centres, &radii, 0.5, skip));
}

#[test]
fn matches_brute_force_in_3d_pile_and_sparse_sets() {
    // A rubble pile: many layers.
    let mut rng = Rng::new(11);
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for _ in 0..1500 {
        centres.push(Point3::new(
            rng.range(-20.0, 20.0),
            rng.range(-20.0, 20.0),
            rng.range(-8.0, 4.0),
        ));
        radii.push(rng.range(0.3, 1.2));
    }
    for skin in [0.0, 0.3] {
        assert_same(&centres, &radii, skin);
    }
    // Sparse: 500 bodies over 1 km.
    let mut rng = Rng::new(12);
    let centres: Vec<_> = (0..500)
        .map(|_| Point3::new(rng.range(0.0, 1e3), rng.range(0.0, 1e3), 0.0))
        .collect();
    let radii: Vec<_> = (0..500).map(|_| rng.range(1.0, 20.0)).collect();
    assert_same(&centres, &radii, 0.5);
}

#[test]
fn matches_brute_force_with_power_law_sizes_and_huge_bodies() {
    // Floe sizes from a power law (several levels), a structure partly outside the field,
    // and a body much larger than the whole field.
    let mut rng = Rng::new(21);
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for _ in 0..2500 {
        centres.push(Point3::new(
            rng.range(0.0, 300.0),
            rng.range(0.0, 300.0),
            rng.range(-0.5, 0.5),
        ));
        // r ∝ u^{-1/2}: N(> r) ∝ r^{-2}, clipped.
        radii.push((0.4 / rng.range(1e-3, 1.0).sqrt()).min(60.0));
    }
    centres.push(Point3::new(-10.0, 150.0, 0.0));
    radii.push(25.0);
    centres.push(Point3::new(150.0, 150.0, -5000.0));
    radii.push(4990.0);
    centres.push(Point3::new(1e5, 0.0, 0.0)); // a large body far outside every grid
    radii.push(200.0);
    for skin in [0.0, 0.2, 2.0] {
        assert_same(&centres, &radii, skin);
    }
}

#[test]
fn empty_and_single_body() {
    assert!(find(&[], &[], 0.1).is_empty());
    assert!(find(&[Point3::origin()], &[1.0], 0.1).is_empty());
    // Mismatched lengths use the common prefix.
    assert!(find(&[Point3::origin(), Point3::origin()], &[1.0], 0.1).is_empty());
}

#[test]
fn coincident_bodies() {
    let centres = vec![Point3::new(3.0, -4.0, 0.5); 60];
    let radii = vec![1.0; 60];
    let pairs = find(&centres, &radii, 0.1);
    assert_eq!(pairs.len(), 60 * 59 / 2);
    assert_eq!(pairs, brute_force(&centres, &radii, 0.1, |_, _| false));
    // Zero radius and zero skin: |d| < 0 never holds.
    assert!(find(&centres, &[0.0; 60], 0.0).is_empty());
    // Zero radius but a skin: all pairs.
    assert_eq!(find(&centres, &[0.0; 60], 0.1).len(), 60 * 59 / 2);
}

#[test]
fn non_finite_and_invalid_bodies_are_skipped() {
    let (mut centres, mut radii) = floe_field(5);
    centres[3] = Point3::new(f64::NAN, 1.0, 0.0);
    centres[10] = Point3::new(5.0, f64::INFINITY, 0.0);
    centres[11] = Point3::new(5.0, 5.0, f64::NEG_INFINITY);
    centres[12] = Point3::new(f64::MAX, -f64::MAX, 0.0); // finite, extreme
    radii[20] = f64::NAN;
    radii[21] = f64::INFINITY;
    radii[22] = -1.0;
    let pairs = find(&centres, &radii, 0.3);
    for bad in [3, 10, 11, 20, 21, 22] {
        assert!(pairs.iter().all(|p| p.0 != bad && p.1 != bad));
    }
    assert_eq!(pairs, brute_force(&centres, &radii, 0.3, |_, _| false));

    // Everything invalid, or a NaN skin: no pairs, no panic.
    let nan = vec![Point3::new(f64::NAN, f64::NAN, f64::NAN); 10];
    assert!(find(&nan, &[1.0; 10], 0.1).is_empty());
    assert!(find(&centres, &radii, f64::NAN).is_empty());
    // A negative skin shrinks the spheres.
    assert_same(&centres, &radii, -0.5);
}

#[test]
fn far_apart_bodies() {
    // 30 × 30 sites 1e6 m apart, each with two touching bodies and one just out of reach.
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for a in 0..30 {
        for b in 0..30 {
            let c = Point3::new(a as f64 * 1e6, b as f64 * 1e6 - 7e6, 1e3 * (a % 3) as f64);
            centres.push(c);
            centres.push(c + Vector3::new(1.9, 0.0, 0.0));
            centres.push(c + Vector3::new(-2.1, 0.0, 0.0));
            radii.extend([1.0, 1.0, 1.0]);
        }
    }
    let pairs = find(&centres, &radii, 0.0);
    assert_eq!(pairs.len(), 900);
    assert!(pairs
        .iter()
        .all(|&(i, j)| i.is_multiple_of(3) && j == i + 1));
    assert_eq!(pairs, brute_force(&centres, &radii, 0.0, |_, _| false));

    // Spread over ~1e9 cells on all three axes (the grid is clamped) with a cluster at the
    // origin and touching pairs at the corners of the cube.
    let mut rng = Rng::new(31);
    let mut centres = Vec::new();
    for _ in 0..300 {
        centres.push(Point3::new(
            rng.range(-10.0, 10.0),
            rng.range(-10.0, 10.0),
            rng.range(-10.0, 10.0),
        ));
    }
    for k in 0..8 {
        let s = |b: usize| if k & b == 0 { -1e9 } else { 1e9 };
        let c = Point3::new(s(1), s(2), s(4));
        centres.push(c);
        centres.push(c + Vector3::new(0.0, 0.0, 1.5));
    }
    let radii = vec![1.0; centres.len()];
    let n = assert_same(&centres, &radii, 0.1);
    assert!(n > 8, "{n}");

    // Two bodies at opposite ends of the f64 range.
    let centres = [
        Point3::new(-1e300, 0.0, 0.0),
        Point3::new(1e300, 1e300, 0.0),
        Point3::new(1e300, 1e300, 1.0),
    ];
    assert_eq!(find(&centres, &[1.0; 3], 0.0), vec![(1, 2)]);
}

#[test]
fn deterministic_under_permutation_and_reuse() {
    let (centres, radii) = floe_field(6);
    let mut bp = BroadPhase::new();
    let mut first = Vec::new();
    bp.find_pairs(&centres, &radii, 0.2, &mut first, |_, _| false);
    // Reversed input order: same pairs, renamed.
    let n = centres.len() as u32;
    let rc: Vec<_> = centres.iter().rev().copied().collect();
    let rr: Vec<_> = radii.iter().rev().copied().collect();
    let mut rev = Vec::new();
    bp.find_pairs(&rc, &rr, 0.2, &mut rev, |_, _| false);
    let mut renamed: Vec<_> = rev.iter().map(|&(i, j)| (n - 1 - j, n - 1 - i)).collect();
    renamed.sort_unstable();
    assert_eq!(renamed, first);
    // Reuse on a smaller then the same problem.
    let mut small = Vec::new();
    bp.find_pairs(&centres[..100], &radii[..100], 0.2, &mut small, |_, _| {
        false
    });
    assert_eq!(
        small,
        brute_force(&centres[..100], &radii[..100], 0.2, |_, _| false)
    );
    let mut again = Vec::new();
    bp.find_pairs(&centres, &radii, 0.2, &mut again, |_, _| false);
    assert_eq!(again, first);
}

#[test]
fn warm_broad_phase_does_not_allocate() {
    let (mut centres, radii) = floe_field(7);
    let mut bp = BroadPhase::new();
    let mut pairs = Vec::new();
    bp.find_pairs(&centres, &radii, 0.5, &mut pairs, |_, _| false);
    // Small motions, as between two rebuilds.
    let mut rng = Rng::new(8);
    for c in centres.iter_mut() {
        c.x += rng.range(-0.05, 0.05);
        c.y += rng.range(-0.05, 0.05);
    }
    bp.find_pairs(&centres, &radii, 0.5, &mut pairs, |_, _| false);
    let before = allocations();
    bp.find_pairs(&centres, &radii, 0.5, &mut pairs, |_, _| false);
    assert_eq!(allocations(), before, "warm find_pairs allocated");
    assert_eq!(pairs, brute_force(&centres, &radii, 0.5, |_, _| false));
}

#[test]
fn skin_exceeded_at_half_skin() {
    let skin = 0.2;
    let reference: Vec<_> = (0..50)
        .map(|i| Point3::new(i as f64 * 3.0, 1.0, 0.0))
        .collect();
    assert!(!skin_exceeded(&reference, &reference, skin));
    let dir = Vector3::new(1.0, -2.0, 0.5).normalize();
    for (factor, expected) in [(1.0 - 1e-9, false), (1.0 + 1e-9, true)] {
        let mut moved = reference.clone();
        moved[17] += dir * (0.5 * skin * factor);
        assert_eq!(
            skin_exceeded(&moved, &reference, skin),
            expected,
            "{factor}"
        );
        // All bodies moved by just under half the skin: still fine.
        if !expected {
            let all: Vec<_> = reference.iter().map(|p| p + dir * 0.0999999).collect();
            assert!(!skin_exceeded(&all, &reference, skin));
        }
    }
    // Zero skin: any motion counts.
    let mut moved = reference.clone();
    moved[0].z += 1e-12;
    assert!(skin_exceeded(&moved, &reference, 0.0));
    assert!(!skin_exceeded(&reference, &reference, 0.0));
    // Bad input is conservative.
    assert!(skin_exceeded(&reference[..3], &reference, skin));
    assert!(skin_exceeded(&reference, &reference, f64::NAN));
    assert!(skin_exceeded(&reference, &reference, -1.0));
    let mut nan_now = reference.clone();
    nan_now[5].x = f64::NAN;
    assert!(skin_exceeded(&nan_now, &reference, skin));
    assert!(skin_exceeded(&reference, &nan_now, skin));
    // Non-finite then and now: skipped by the broad phase both times, no missed contact.
    assert!(!skin_exceeded(&nan_now, &nan_now, skin));
    assert!(!skin_exceeded(&[], &[], skin));
}
