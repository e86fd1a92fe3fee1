//! Distance between two convex cores: GJK on their vertex sets, with a separating-axis
//! fallback when the cores themselves overlap.
//!
//! Method: Gilbert–Johnson–Keerthi iteration on the Minkowski difference A − B, with
//! support points found by scanning the (few) vertices and the closest point of each
//! simplex found by exact barycentric sub-simplex search (Johnson's distance sub-algorithm in
//! the signed-area form). It stops when the gap between the lower and upper distance bounds
//! is below 1e-12 of the squared distance, which is exact to rounding for polytopes. When the
//! cores interpenetrate (possible only under deep overlap, δ > r₁ + r₂), the distance is
//! zero and [`penetration`] gives the minimum-translation axis from the face normals and
//! edge–edge cross products (exact for convex polytopes).

use nalgebra::{Point3, Vector3};

/// Closest points between two cores that do not interpenetrate.
#[derive(Clone, Copy, Debug)]
pub struct ClosestPoints {
    /// Closest point on core A, world frame, m.
    pub on_a: Point3<f64>,
    /// Closest point on core B, world frame, m.
    pub on_b: Point3<f64>,
    /// Distance |on_b − on_a|, m (0 when the cores touch or overlap).
    pub distance: f64,
}

#[derive(Clone, Copy)]
struct SimplexPoint {
    w: Vector3<f64>,
    a: Vector3<f64>,
    b: Vector3<f64>,
}

fn support(vertices: &[Point3<f64>], direction: &Vector3<f64>) -> Vector3<f64> {
    let mut best = vertices[0].coords;
    let mut best_dot = best.dot(direction);
    for v in &vertices[1..] {
        let d = v.coords.dot(direction);
        if d > best_dot {
            best_dot = d;
            best = v.coords;
        }
    }
    best
}

/// Closest points of the convex hulls of `a` and `b` (world-frame vertices; each non-empty).
/// `initial_direction` seeds the search (for instance the centre-to-centre vector from A to B).
/// Returns distance 0 when the hulls overlap.
pub fn closest_points(
    a: &[Point3<f64>],
    b: &[Point3<f64>],
    initial_direction: &Vector3<f64>,
) -> ClosestPoints {
    let mut d = if initial_direction.norm_squared() > 0.0 {
        -initial_direction
    } else {
        Vector3::x()
    };
    // v is the current closest point of the simplex to the origin, in A − B.
    let sa = support(a, &-d);
    let sb = support(b, &d);
    let mut simplex = [SimplexPoint {
        w: sa - sb,
        a: sa,
        b: sb,
    }; 4];
    let mut count = 1;
    let mut lambdas = [1.0, 0.0, 0.0, 0.0];
    let mut v = simplex[0].w;
    for _ in 0..64 {
        let vv = v.norm_squared();
        if vv <= 1e-30 {
            break;
        }
        d = v;
        let sa = support(a, &-d);
        let sb = support(b, &d);
        let w = sa - sb;
        // Lower bound test: no progress possible.
        if vv - v.dot(&w) <= 1e-12 * vv {
            break;
        }
        if simplex[..count]
            .iter()
            .any(|p| (p.w - w).norm_squared() <= 1e-24 * vv.max(1e-30))
        {
            break;
        }
        simplex[count] = SimplexPoint { w, a: sa, b: sb };
        count += 1;
        let (new_count, new_v) = reduce_simplex(&mut simplex, count, &mut lambdas);
        count = new_count;
        if new_v.norm_squared() >= vv {
            // Rounding stalled the iteration; the previous v is the answer.
            break;
        }
        v = new_v;
        if count == 4 {
            break;
        }
    }
    let mut on_a = Vector3::zeros();
    let mut on_b = Vector3::zeros();
    for k in 0..count {
        on_a += simplex[k].a * lambdas[k];
        on_b += simplex[k].b * lambdas[k];
    }
    let distance = (on_b - on_a).norm();
    ClosestPoints {
        on_a: Point3::from(on_a),
        on_b: Point3::from(on_b),
        distance,
    }
}

/// Replaces the simplex by its smallest sub-simplex containing the point closest to the
/// origin; returns the new size and that point; `lambdas` are its barycentric weights.
/// Every subset that holds the newest point is tried (the closest point always involves it);
/// no allocation.
fn reduce_simplex(
    s: &mut [SimplexPoint; 4],
    count: usize,
    lambdas: &mut [f64; 4],
) -> (usize, Vector3<f64>) {
    let newest = count - 1;
    let mut best_dist = f64::INFINITY;
    let mut best_idx = [newest, 0, 0, 0];
    let mut best_len = 1;
    let mut best_l = [1.0, 0.0, 0.0, 0.0];
    for mask in 0u32..(1 << newest) {
        let mut idx = [0usize; 4];
        let mut len = 0;
        for k in 0..newest {
            if mask & (1 << k) != 0 {
                idx[len] = k;
                len += 1;
            }
        }
        idx[len] = newest;
        len += 1;
        let mut pts = [Vector3::zeros(); 4];
        for k in 0..len {
            pts[k] = s[idx[k]].w;
        }
        if let Some(l) = barycentric_closest(&pts[..len]) {
            if len == 1 || l[..len].iter().all(|&x| x > 0.0) {
                let mut p = Vector3::zeros();
                for k in 0..len {
                    p += pts[k] * l[k];
                }
                let dist = p.norm_squared();
                if dist < best_dist {
                    best_dist = dist;
                    best_idx = idx;
                    best_len = len;
                    best_l = l;
                }
            }
        }
    }
    let old = *s;
    let mut v = Vector3::zeros();
    for k in 0..best_len {
        s[k] = old[best_idx[k]];
        lambdas[k] = best_l[k];
        v += s[k].w * best_l[k];
    }
    (best_len, v)
}

/// Barycentric weights of the origin's projection onto the affine hull of `pts` (1–4 points);
/// None if the points are affinely dependent.
fn barycentric_closest(pts: &[Vector3<f64>]) -> Option<[f64; 4]> {
    match pts.len() {
        1 => Some([1.0, 0.0, 0.0, 0.0]),
        2 => {
            let e = pts[1] - pts[0];
            let ee = e.norm_squared();
            if ee <= 1e-300 {
                return None;
            }
            let t = -pts[0].dot(&e) / ee;
            Some([1.0 - t, t, 0.0, 0.0])
        }
        3 => {
            let (e1, e2) = (pts[1] - pts[0], pts[2] - pts[0]);
            let (a11, a12, a22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
            let det = a11 * a22 - a12 * a12;
            if det <= 1e-14 * a11 * a22 {
                return None;
            }
            let (b1, b2) = (-pts[0].dot(&e1), -pts[0].dot(&e2));
            let u = (b1 * a22 - b2 * a12) / det;
            let w = (a11 * b2 - a12 * b1) / det;
            Some([1.0 - u - w, u, w, 0.0])
        }
        4 => {
            let m = nalgebra::Matrix3::from_columns(&[
                pts[1] - pts[0],
                pts[2] - pts[0],
                pts[3] - pts[0],
            ]);
            let det = m.determinant();
            let scale =
                (pts[1] - pts[0]).norm() * (pts[2] - pts[0]).norm() * (pts[3] - pts[0]).norm();
            if det.abs() <= 1e-12 * scale {
                return None;
            }
            let x = m.try_inverse()? * (-pts[0]);
            Some([1.0 - x.x - x.y - x.z, x.x, x.y, x.z])
        }
        _ => None,
    }
}

/// Penetration of two overlapping cores: the unit axis `normal` (pointing from A to B) along
/// which the smallest translation of B, by `depth` (m), separates them. Candidate axes are
/// the face normals of both cores and the cross products of their edge directions.
pub fn penetration(
    a: &[Point3<f64>],
    a_face_normals: impl Iterator<Item = Vector3<f64>>,
    a_edges: impl Iterator<Item = Vector3<f64>> + Clone,
    b: &[Point3<f64>],
    b_face_normals: impl Iterator<Item = Vector3<f64>>,
    b_edges: impl Iterator<Item = Vector3<f64>> + Clone,
    a_to_b: &Vector3<f64>,
) -> (Vector3<f64>, f64) {
    let mut best = (
        if a_to_b.norm() > 0.0 {
            a_to_b.normalize()
        } else {
            Vector3::z()
        },
        f64::INFINITY,
    );
    let mut test = |axis: Vector3<f64>| {
        let n = axis.norm();
        if n < 1e-9 {
            return;
        }
        let mut axis = axis / n;
        if axis.dot(a_to_b) < 0.0 {
            axis = -axis;
        }
        let max_a = a
            .iter()
            .map(|p| p.coords.dot(&axis))
            .fold(f64::NEG_INFINITY, f64::max);
        let min_b = b
            .iter()
            .map(|p| p.coords.dot(&axis))
            .fold(f64::INFINITY, f64::min);
        let depth = max_a - min_b;
        if depth < best.1 {
            best = (axis, depth);
        }
    };
    for n in a_face_normals {
        test(n);
    }
    for n in b_face_normals {
        test(n);
    }
    for ea in a_edges {
        for eb in b_edges.clone() {
            test(ea.cross(&eb));
        }
    }
    best
}
