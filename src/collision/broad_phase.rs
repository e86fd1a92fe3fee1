//! Broad phase: candidate contact pairs from bounding spheres, with a Verlet skin.
//!
//! # Contract
//!
//! [`BroadPhase::find_pairs`] reports every pair `(i, j)`, `i < j`, of *valid* bodies whose
//! bounding spheres, each enlarged by `skin / 2`, overlap:
//!
//! ```text
//! |c_i − c_j| < r_i + r_j + skin,
//! evaluated exactly as   s = (r_i + r_j) + skin;   s > 0  &&  dx·dx + dy·dy + dz·dz < s·s
//! ```
//!
//! in f64 (the sums are symmetric in `i`, `j`, so the result does not depend on any internal
//! order). A body is valid when its centre is finite and its radius is finite and `≥ 0`; other
//! bodies are skipped (never a panic). The output is sorted lexicographically by `(i, j)` and has
//! no duplicates, so it is deterministic: it depends on the inputs only, not on the grid.
//! `skin` is meant to be `≥ 0`; a negative skin shrinks the spheres by the formula above, a NaN
//! skin finds no pair, an infinite one every pair.
//!
//! # Assumptions
//!
//! Each body is represented by a bounding sphere (centre, radius) supplied by the caller, e.g.
//! the bounding sphere of a dilated shape; the broad phase knows nothing else about shapes.
//! Nothing is assumed about the sizes (a structure or a ship may be thousands of times larger
//! than a floe) or the spread of the bodies; the layout is fastest when the bodies form a layer
//! thinner than a cell (floes near z = 0), which then needs only a 2D neighbourhood.
//!
//! # Method
//!
//! A *hierarchical uniform cell grid* built from sorted arrays (no hash map, no per-call
//! allocation once the buffers are warm, memory `O(n)` whatever the spread of the bodies).
//!
//! 1. **Half extents.** Each valid body gets `h = max(r + skin/2, 0)`; two bodies can only pair
//!    when `|c_i − c_j| < h_i + h_j`.
//! 2. **Levels by size.** The bodies are split into levels. A level takes every remaining body
//!    with `h ≤ 4 · median(h)` (all of them, without computing the median, when
//!    `max h ≤ 4 · min h`); the rest go to the next level, which does the same. At least half of
//!    the remaining bodies go into each level, so there are at most `log2 n + 1` levels, and a
//!    single huge body (a structure, a ship) among floes sits alone in its own level instead of
//!    making every cell huge. *Why 4:* the cell edge is `2·max h` of its level, so the factor
//!    bounds how many small bodies share a cell with the largest of its level (up to about 20
//!    median discs per cell in a dense layer); smaller factors create more levels and more
//!    cross-level queries, larger ones more tests per cell.
//! 3. **One grid per level.** Cell edge `a = 2 · max h · (1 + 1e-6) + 16 ε · extent` (the margin
//!    keeps the neighbour rule below exact under rounding, also for coordinates far from the
//!    origin). Since two bodies of the level pair only if every `|Δx| < h_i + h_j ≤ a`, a body's
//!    partners lie in its own or one of the 26 adjacent cells (cell = the one holding the centre).
//!    Cell coordinates are taken relative to the level's bounding box and linearised as
//!    `key = (z·Y + y)·X + x` with one padding cell on every side, so `key ± 1` never wraps onto
//!    another row. Bodies are sorted by key with a stable LSD radix (counting) sort, giving a
//!    list of occupied cells only: empty space costs nothing. A body layer thinner than a cell
//!    occupies one z-layer, so the grid is effectively 2D for a floe field.
//! 4. **Sweep.** Cells are visited in key order; each is tested against itself and its 13
//!    "forward" neighbours (x+1; the row y+1; the three rows of z+1), which lie in 5 key ranges
//!    whose bounds grow with the key, so 4 monotone cursors find them without searching (1 in a
//!    flat level). The cells of a key range are consecutive in the sorted arrays and so are
//!    their bodies, so each body is tested against contiguous slices, and candidates are written
//!    without a data-dependent branch. Each unordered pair of bodies is tested once.
//! 5. **Across levels.** Each body of a coarser level queries every finer level's grid with the
//!    box `c ± (H + a/2)` (widened by a cell), row by row with a binary search per row, or by a
//!    plain scan of that level's bodies when that is cheaper (`rows · (log2 cells + 2) ≥
//!    bodies`: a body far larger than the floe field).
//! 6. **Output.** Raw pairs are bucketed by `i` with a counting sort and each bucket sorted by
//!    `j` (buckets hold a handful of entries), which is `O(n + pairs)`.
//!
//! # Cost
//!
//! For `n` floes of similar size in a dense layer: `O(n)` time with a small constant (about
//! 80 ns per floe on one core of an AMD EPYC, for 1 000 or 10 000 floes, see
//! `examples/bench_broad_phase.rs`), memory `O(n + pairs)`; the level split costs an `O(n)`
//! median selection only when the sizes differ by more than a factor 4. Worst cases are inherent to the output
//! (all bodies within reach of each other gives `n²/2` pairs). Coordinates spread over more than
//! about 2²⁰ cells on all three axes at once are clamped onto the grid edge, which stays correct
//! but may get slow; such spreads are far outside this solver's use.
//!
//! # Rebuild criterion
//!
//! With a skin `s`, the pair list stays complete until some body has moved more than `s / 2`
//! from where it was at the last rebuild (two bodies closing in on each other each use half);
//! [`skin_exceeded`] tests exactly that.

use nalgebra::Point3;

/// A level keeps the bodies with `h ≤ SIZE_RATIO · median(h)` of those left (see module doc).
const SIZE_RATIO: f64 = 4.0;
/// Relative widening of the cell edge over `2 · max h`, against rounding.
const CELL_MARGIN: f64 = 1e-6;
/// Widening of the cell edge per metre of level extent, against rounding of far coordinates.
const EXTENT_MARGIN: f64 = 16.0 * f64::EPSILON;
/// Largest product of the padded grid dimensions, so that keys and key offsets fit in a `u64`.
const MAX_KEYS: u128 = 1 << 62;
/// Axis cap applied to y and z when a grid would not fit `MAX_KEYS` (x takes what is left).
const AXIS_CAP: u64 = 1 << 20;

/// Reusable broad-phase state: all buffers are kept between calls, so once warmed up (after a
/// call with at least as many bodies and pairs) [`BroadPhase::find_pairs`] allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct BroadPhase {
    levels: Vec<Level>,
    /// Half extent `h` of each body, indexed by body id (garbage for invalid bodies).
    half: Vec<f64>,
    /// Body ids not yet assigned to a level / the ones passed on to the next level.
    pending: Vec<u32>,
    next: Vec<u32>,
    scratch_h: Vec<f64>,
    sort: RadixBuffers,
    /// Pairs `(i, j)`, `i < j`, in discovery order.
    raw: Sink,
    /// Bucket offsets for the final counting sort.
    bucket: Vec<u32>,
}

/// One level of the hierarchy: a uniform grid over bodies of comparable size.
#[derive(Debug, Clone, Default)]
struct Level {
    /// Bodies of this level, ascending ids.
    members: Vec<u32>,
    origin: [f64; 3],
    inv_cell: f64,
    /// Half a cell edge, the reach of the largest body of the level.
    half_cell: f64,
    /// Largest occupied (unpadded) cell coordinate per axis, after capping.
    max_cell: [u64; 3],
    /// The same, before capping, as f64 (to reject query boxes beyond the occupied region).
    max_cell_f: [f64; 3],
    /// Padded dimension along x, and along x times y.
    dim_x: u64,
    dim_yx: u64,
    /// Occupied cells, ascending keys.
    cell_keys: Vec<u64>,
    /// `cell_start[c]..cell_start[c + 1]` indexes `pos` and `ids` for cell `c`.
    cell_start: Vec<u32>,
    /// Centre and radius of the bodies, sorted by cell.
    pos: Vec<[f64; 4]>,
    ids: Vec<u32>,
}

#[derive(Debug, Clone, Default)]
struct RadixBuffers {
    keys: Vec<u64>,
    vals: Vec<u32>,
    tmp_keys: Vec<u64>,
    tmp_vals: Vec<u32>,
    hist: Vec<u32>,
}

impl BroadPhase {
    /// An empty broad phase; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Candidate pairs `(i, j)`, `i < j`, whose bounding spheres, each enlarged by `skin / 2`,
    /// overlap: `|c_i − c_j| < r_i + r_j + skin` (evaluated as described in the
    /// [module doc](self)). Written into `pairs` (cleared first), sorted lexicographically by
    /// `(i, j)`, no duplicates. `skip_pair(i, j)` (called with `i < j`, only for pairs that pass
    /// the sphere test) lets the caller exclude pairs, e.g. two fixed bodies; may be
    /// `|_, _| false`.
    ///
    /// Bodies with a non-finite centre or a non-finite or negative radius are skipped. Only the
    /// first `min(centres.len(), radii.len())` bodies are considered.
    pub fn find_pairs(
        &mut self,
        centres: &[Point3<f64>],
        radii: &[f64],
        skin: f64,
        pairs: &mut Vec<(u32, u32)>,
        skip_pair: impl Fn(u32, u32) -> bool,
    ) {
        pairs.clear();
        self.raw.len = 0;
        let n = centres.len().min(radii.len()).min(u32::MAX as usize);
        if n < 2 || skin.is_nan() {
            return;
        }
        let centres = &centres[..n];
        let radii = &radii[..n];

        // 1. Valid bodies and half extents.
        let half_skin = 0.5 * skin;
        self.half.clear();
        self.half.resize(n, 0.0);
        self.pending.clear();
        for (i, (c, &r)) in centres.iter().zip(radii).enumerate() {
            if c.x.is_finite() && c.y.is_finite() && c.z.is_finite() && r.is_finite() && r >= 0.0 {
                let h = r + half_skin;
                self.half[i] = if h > 0.0 { h } else { 0.0 };
                self.pending.push(i as u32);
            }
        }
        if self.pending.len() < 2 {
            return;
        }

        // 2.–3. Levels and their grids.
        let mut n_levels = 0;
        while !self.pending.is_empty() {
            if self.levels.len() == n_levels {
                self.levels.push(Level::default());
            }
            let level = &mut self.levels[n_levels];
            let h_max = split_level(
                &self.pending,
                &self.half,
                &mut self.scratch_h,
                &mut level.members,
                &mut self.next,
            );
            level.build(centres, radii, h_max, &mut self.sort);
            n_levels += 1;
            std::mem::swap(&mut self.pending, &mut self.next);
        }
        let levels = &self.levels[..n_levels];

        // 4. Pairs within each level.
        for level in levels {
            level.sweep(skin, &mut self.raw, &skip_pair);
        }
        // 5. Pairs across levels: every coarser body queries every finer grid.
        for (l, fine) in levels.iter().enumerate() {
            for coarse in &levels[l + 1..] {
                for &b in &coarse.members {
                    let p = centres[b as usize];
                    let query = [p.x, p.y, p.z, radii[b as usize]];
                    fine.query(
                        b,
                        query,
                        self.half[b as usize],
                        skin,
                        &mut self.raw,
                        &skip_pair,
                    );
                }
            }
        }

        // 6. Sort: counting sort by i, then each bucket by j.
        sort_pairs(&self.raw.buf[..self.raw.len], n, &mut self.bucket, pairs);
    }
}

/// True when some body moved more than half the skin since the positions in `reference`
/// (the centres at the last rebuild), i.e. a contact could have been missed if not rebuilt.
///
/// Half the skin per body is enough because two bodies moving towards each other each use
/// half. Conservative on bad input: returns `true` when the lengths differ, when `skin` is
/// negative or NaN, and when a displacement is not finite — except for a body whose centre is
/// non-finite both now and at the reference, which [`BroadPhase::find_pairs`] skipped and still
/// skips, so it cannot have a missed contact.
pub fn skin_exceeded(centres: &[Point3<f64>], reference: &[Point3<f64>], skin: f64) -> bool {
    if centres.len() != reference.len() {
        return true;
    }
    let half = 0.5 * skin;
    if half.is_nan() || half < 0.0 {
        return true;
    }
    let limit2 = half * half;
    centres.iter().zip(reference).any(|(c, r)| {
        let d2 = (c - r).norm_squared();
        if d2 <= limit2 {
            false
        } else if d2 > limit2 {
            true
        } else {
            // NaN: some coordinate is non-finite.
            let finite = |p: &Point3<f64>| p.x.is_finite() && p.y.is_finite() && p.z.is_finite();
            finite(c) || finite(r)
        }
    })
}

/// The exact pair criterion of the module doc.
#[inline(always)]
fn spheres_overlap(a: &[f64; 4], b: &[f64; 4], skin: f64) -> bool {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    let dz = a[2] - b[2];
    let s = a[3] + b[3] + skin;
    s > 0.0 && dx * dx + dy * dy + dz * dz < s * s
}

/// Pair buffer written without a branch per candidate: every candidate is stored, and the
/// length only advances for kept ones. `buf` keeps its size between calls (no refill).
#[derive(Debug, Clone, Default)]
struct Sink {
    buf: Vec<(u32, u32)>,
    len: usize,
}

impl Sink {
    /// Makes room for `m` more candidates.
    #[inline(always)]
    fn reserve(&mut self, m: usize) {
        if self.buf.len() < self.len + m {
            let size = (self.len + m).max(2 * self.buf.len()).max(256);
            self.buf.resize(size, (0, 0));
        }
    }

    /// Stores the pair `(min, max)` of `a`, `b`; keeps it if `overlap` and the caller does not
    /// skip it (`skip` is only called for overlapping pairs). Call `reserve` first.
    #[inline(always)]
    fn put(&mut self, a: u32, b: u32, overlap: bool, skip: &impl Fn(u32, u32) -> bool) {
        let (i, j) = (a.min(b), a.max(b));
        let keep = overlap && !skip(i, j);
        self.buf[self.len] = (i, j);
        self.len += keep as usize;
    }
}

/// Moves the bodies of `pending` that belong to the next level into `members` and the others
/// into `rest` (both keep ascending order); returns the largest half extent in `members`.
fn split_level(
    pending: &[u32],
    half: &[f64],
    scratch: &mut Vec<f64>,
    members: &mut Vec<u32>,
    rest: &mut Vec<u32>,
) -> f64 {
    members.clear();
    rest.clear();
    let (mut h_min, mut h_max) = (f64::INFINITY, 0.0f64);
    for &i in pending {
        let h = half[i as usize];
        h_min = h_min.min(h);
        h_max = h_max.max(h);
    }
    if h_max <= SIZE_RATIO * h_min {
        members.extend_from_slice(pending);
        return h_max;
    }
    scratch.clear();
    scratch.extend(pending.iter().map(|&i| half[i as usize]));
    let mid = scratch.len() / 2;
    let (_, median, _) = scratch.select_nth_unstable_by(mid, f64::total_cmp);
    let threshold = SIZE_RATIO * *median;
    let mut level_max = 0.0f64;
    for &i in pending {
        let h = half[i as usize];
        if h <= threshold {
            level_max = level_max.max(h);
            members.push(i);
        } else {
            rest.push(i);
        }
    }
    level_max
}

impl Level {
    /// Builds the grid over `self.members`, whose largest half extent is `h_max`.
    fn build(
        &mut self,
        centres: &[Point3<f64>],
        radii: &[f64],
        h_max: f64,
        sort: &mut RadixBuffers,
    ) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in &self.members {
            let c = centres[i as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
        let mut cell = 2.0 * h_max * (1.0 + CELL_MARGIN) + EXTENT_MARGIN * extent;
        if cell.is_nan() || cell <= 0.0 {
            // Only bodies with h = 0: they cannot pair with each other, any cell will do.
            cell = 1.0;
        }
        self.origin = lo;
        self.inv_cell = 1.0 / cell;
        self.half_cell = 0.5 * cell;

        // Grid dimensions, capped so that every key fits.
        let mut m = [0u64; 3];
        for k in 0..3 {
            let f = ((hi[k] - lo[k]) * self.inv_cell).floor();
            self.max_cell_f[k] = if f.is_nan() { 0.0 } else { f };
            m[k] = (self.max_cell_f[k] as u64).min(1 << 62);
        }
        let fits =
            |m: &[u64; 3]| (m[0] as u128 + 3) * (m[1] as u128 + 3) * (m[2] as u128 + 3) <= MAX_KEYS;
        if !fits(&m) {
            m[2] = m[2].min(AXIS_CAP);
            m[1] = m[1].min(AXIS_CAP);
            let yz = (m[1] + 3) as u128 * (m[2] + 3) as u128;
            m[0] = m[0].min((MAX_KEYS / yz) as u64 - 3);
        }
        self.max_cell = m;
        self.dim_x = m[0] + 3;
        self.dim_yx = self.dim_x * (m[1] + 3);

        // Keys, then a stable sort by key (members are in ascending id order).
        sort.keys.clear();
        sort.vals.clear();
        let (mut k_min, mut k_max) = (u64::MAX, 0u64);
        for &i in &self.members {
            let key = self.key_of(&centres[i as usize]);
            k_min = k_min.min(key);
            k_max = k_max.max(key);
            sort.keys.push(key);
            sort.vals.push(i);
        }
        sort.sort(k_min, k_max);

        self.cell_keys.clear();
        self.cell_start.clear();
        self.pos.clear();
        self.ids.clear();
        for (idx, (&key, &i)) in sort.keys.iter().zip(&sort.vals).enumerate() {
            if self.cell_keys.last() != Some(&key) {
                self.cell_keys.push(key);
                self.cell_start.push(idx as u32);
            }
            let c = centres[i as usize];
            self.pos.push([c.x, c.y, c.z, radii[i as usize]]);
            self.ids.push(i);
        }
        self.cell_start.push(self.ids.len() as u32);
    }

    /// Padded cell coordinate along axis `k` of a centre inside the level's bounding box.
    #[inline(always)]
    fn coord(&self, x: f64, k: usize) -> u64 {
        // `as` saturates (and maps NaN to 0); x ≥ origin so the value is ≥ 0.
        (((x - self.origin[k]) * self.inv_cell) as u64).min(self.max_cell[k]) + 1
    }

    #[inline(always)]
    fn key_of(&self, c: &Point3<f64>) -> u64 {
        let x = self.coord(c.x, 0);
        let y = self.coord(c.y, 1);
        let z = self.coord(c.z, 2);
        z * self.dim_yx + y * self.dim_x + x
    }

    /// All pairs within the level: each occupied cell against itself and its forward
    /// neighbours. The cells of one row range are consecutive, and so are their bodies, so each
    /// cell tests two contiguous body ranges in a flat layer (five in 3D).
    fn sweep(&self, skin: f64, out: &mut Sink, skip: &impl Fn(u32, u32) -> bool) {
        let keys = &self.cell_keys;
        let start = &self.cell_start;
        let n_cells = keys.len();
        let (x, yx) = (self.dim_x, self.dim_yx);
        // First key of the forward rows (z, y+1), (z+1, y−1), (z+1, y), (z+1, y+1), at x − 1;
        // a flat level (one z-layer) has no z + 1 rows.
        let offsets = [x - 1, yx - x - 1, yx - 1, yx + x - 1];
        let n_rows = if self.max_cell[2] == 0 { 1 } else { 4 };
        let mut cursor = [0usize; 4];
        for a in 0..n_cells {
            let key = keys[a];
            let (s0, s1) = (start[a] as usize, start[a + 1] as usize);
            // The cell itself and the next one on its row (x + 1), which follows it.
            let end = if a + 1 < n_cells && keys[a + 1] == key + 1 {
                start[a + 2] as usize
            } else {
                s1
            };
            for s in s0..s1 {
                self.test_range(s, s + 1..end, skin, out, skip);
            }
            for (off, cur) in offsets[..n_rows].iter().zip(cursor.iter_mut()) {
                let lo = key + off;
                let mut c = *cur;
                while c < n_cells && keys[c] < lo {
                    c += 1;
                }
                *cur = c;
                let mut c_end = c;
                while c_end < n_cells && keys[c_end] <= lo + 2 {
                    c_end += 1;
                }
                if c_end > c {
                    let range = start[c] as usize..start[c_end] as usize;
                    for s in s0..s1 {
                        self.test_range(s, range.clone(), skin, out, skip);
                    }
                }
            }
        }
    }

    /// Body `s` against the bodies `range` (indices into the sorted arrays).
    #[inline(always)]
    fn test_range(
        &self,
        s: usize,
        range: std::ops::Range<usize>,
        skin: f64,
        out: &mut Sink,
        skip: &impl Fn(u32, u32) -> bool,
    ) {
        let (p, i) = (self.pos[s], self.ids[s]);
        out.reserve(range.len());
        for (q, &j) in self.pos[range.clone()].iter().zip(&self.ids[range]) {
            out.put(i, j, spheres_overlap(&p, q, skin), skip);
        }
    }

    /// Pairs between body `id` of a coarser level (centre and radius in `q`, half extent
    /// `h`) and the bodies of this level.
    fn query(
        &self,
        id: u32,
        q: [f64; 4],
        h: f64,
        skin: f64,
        out: &mut Sink,
        skip: &impl Fn(u32, u32) -> bool,
    ) {
        // A body of this level reaches at most half a cell; widen by one cell against rounding.
        let reach = h + self.half_cell;
        let mut lo = [0u64; 3];
        let mut hi = [0u64; 3];
        for k in 0..3 {
            let a = ((q[k] - reach - self.origin[k]) * self.inv_cell).floor() - 1.0;
            let b = ((q[k] + reach - self.origin[k]) * self.inv_cell).floor() + 1.0;
            if b < 0.0 || a > self.max_cell_f[k] {
                return;
            }
            // Saturating casts; NaN (only with an infinite cell or reach) maps to 0.
            lo[k] = (a.max(0.0) as u64).min(self.max_cell[k]) + 1;
            hi[k] = (b.max(0.0) as u64).min(self.max_cell[k]) + 1;
            if a.is_nan() || b.is_nan() {
                lo[k] = 1;
                hi[k] = self.max_cell[k] + 1;
            }
        }
        let rows = (hi[1] - lo[1] + 1) as f64 * (hi[2] - lo[2] + 1) as f64;
        let search_cost = (self.cell_keys.len() as f64).log2() + 2.0;
        if rows * search_cost >= self.ids.len() as f64 {
            out.reserve(self.ids.len());
            for (p, &j) in self.pos.iter().zip(&self.ids) {
                out.put(id, j, spheres_overlap(&q, p, skin), skip);
            }
            return;
        }
        let keys = &self.cell_keys;
        let mut start = 0usize;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = z * self.dim_yx + y * self.dim_x;
                let (k_lo, k_hi) = (row + lo[0], row + hi[0]);
                start += keys[start..].partition_point(|&k| k < k_lo);
                let mut c = start;
                while c < keys.len() && keys[c] <= k_hi {
                    c += 1;
                }
                let r = self.cell_start[start] as usize..self.cell_start[c] as usize;
                out.reserve(r.len());
                for (p, &j) in self.pos[r.clone()].iter().zip(&self.ids[r]) {
                    out.put(id, j, spheres_overlap(&q, p, skin), skip);
                }
            }
        }
    }
}

impl RadixBuffers {
    /// Stable sort of `(keys, vals)` by key, all keys in `k_min..=k_max`.
    fn sort(&mut self, k_min: u64, k_max: u64) {
        let n = self.keys.len();
        if n < 2 || k_min == k_max {
            return;
        }
        let bits = 64 - (k_max - k_min).leading_zeros();
        // Digits of about log2(n) + 1 bits: the histogram stays within ~2n entries.
        let target = (usize::BITS - n.leading_zeros() + 1).clamp(8, 16);
        let passes = bits.div_ceil(target);
        let width = bits.div_ceil(passes);
        let mask = (1u64 << width) - 1;
        self.tmp_keys.resize(n, 0);
        self.tmp_vals.resize(n, 0);
        for pass in 0..passes {
            let shift = pass * width;
            let digit = |k: u64| (((k - k_min) >> shift) & mask) as usize;
            self.hist.clear();
            self.hist.resize(1 << width, 0);
            for &k in &self.keys {
                self.hist[digit(k)] += 1;
            }
            let mut sum = 0u32;
            for h in self.hist.iter_mut() {
                let c = *h;
                *h = sum;
                sum += c;
            }
            for (&k, &v) in self.keys.iter().zip(&self.vals) {
                let d = digit(k);
                let at = self.hist[d] as usize;
                self.hist[d] += 1;
                self.tmp_keys[at] = k;
                self.tmp_vals[at] = v;
            }
            std::mem::swap(&mut self.keys, &mut self.tmp_keys);
            std::mem::swap(&mut self.vals, &mut self.tmp_vals);
        }
    }
}

/// Writes `raw` (pairs with `i < j < n`, any order) into `out`, sorted by `(i, j)`, deduplicated.
fn sort_pairs(raw: &[(u32, u32)], n: usize, bucket: &mut Vec<u32>, out: &mut Vec<(u32, u32)>) {
    out.clear();
    if raw.is_empty() {
        return;
    }
    bucket.clear();
    bucket.resize(n + 1, 0);
    for &(i, _) in raw {
        bucket[i as usize + 1] += 1;
    }
    for i in 1..=n {
        bucket[i] += bucket[i - 1];
    }
    out.resize(raw.len(), (0, 0));
    for &(i, j) in raw {
        let at = &mut bucket[i as usize];
        out[*at as usize] = (i, j);
        *at += 1;
    }
    // Now bucket[i] is the end of bucket i, i.e. the start of bucket i + 1.
    let mut start = 0usize;
    for &end in &bucket[..n] {
        let end = end as usize;
        let b = &mut out[start..end];
        if b.len() > 1 {
            if b.len() <= 16 {
                insertion_sort_by_j(b);
            } else {
                b.sort_unstable_by_key(|p| p.1);
            }
        }
        start = end;
    }
    out.dedup();
}

#[inline]
fn insertion_sort_by_j(b: &mut [(u32, u32)]) {
    for s in 1..b.len() {
        let v = b[s];
        let mut t = s;
        while t > 0 && b[t - 1].1 > v.1 {
            b[t] = b[t - 1];
            t -= 1;
        }
        b[t] = v;
    }
}
