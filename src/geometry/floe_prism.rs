//! Element builders: the cores of floe prisms and boxes (physics §1).
//!
//! Builders take the *outer* size of the element (what the dilated shape should measure) and
//! return the core that, dilated by r, has that size: a floe of planform P and thickness h
//! has the prism of P shrunk inwards by r as its core, thickness h − 2r.

use nalgebra::{Point3, Vector3};

use super::{ConvexCore, GeometryError};

/// Relative tolerance (of the planform's extent) for coincident points, collinear turns
/// and vanishing edges.
const PLANFORM_TOLERANCE: f64 = 1e-9;

/// Core of a floe prism: `planform` (world x, y, m) is the floe's outer planform after
/// dilation, a convex polygon in either orientation (clockwise is reversed to
/// counter-clockwise); `thickness` h (m) the floe's full thickness; `dilation_radius` r ≥ 0.
///
/// The core is the prism of the planform shrunk inwards by r (every edge line moved inwards
/// by r, consecutive moved lines intersected), spanning z ∈ [−(h/2 − r), h/2 − r], so the
/// dilated floe spans z ∈ [−h/2, h/2] and its planform is `planform` with corners rounded
/// to radius r. Vertices of the core are in the planform's frame (not centred).
///
/// Errors: fewer than 3 points, coincident points, collinear points or zero area
/// ([`GeometryError::Degenerate`]); a NaN or infinite coordinate
/// ([`GeometryError::NonFinite`], index of the point); a reflex vertex or a polygon that
/// winds more than once ([`GeometryError::NonConvex`], index of the vertex); thickness or
/// radius not finite, thickness ≤ 0, radius < 0 ([`GeometryError::InvalidValue`]);
/// h ≤ 2r, planform inradius ≤ r, or an edge that vanishes when the planform is shrunk by r
/// ([`GeometryError::TooThin`]). Points that are collinear with their neighbours are
/// accepted and dropped from the core. Also the errors of [`ConvexCore::from_points`] (more
/// than 128 planform points).
pub fn floe_prism_core(
    planform: &[[f64; 2]],
    thickness: f64,
    dilation_radius: f64,
) -> Result<ConvexCore, GeometryError> {
    let r = dilation_radius;
    if !(r.is_finite() && r >= 0.0) {
        return Err(GeometryError::InvalidValue(format!(
            "dilation radius must be finite and ≥ 0, got {r}"
        )));
    }
    if !(thickness.is_finite() && thickness > 0.0) {
        return Err(GeometryError::InvalidValue(format!(
            "floe thickness must be finite and > 0, got {thickness}"
        )));
    }
    let half = 0.5 * thickness - r;
    if half <= 0.0 {
        return Err(GeometryError::TooThin(format!(
            "floe thickness {thickness} m ≤ 2 × dilation radius {r} m: a floe cannot be thinner than twice the \
             dilation radius"
        )));
    }
    let shrunk = shrunk_planform(planform, r)?;
    let width = shrunk
        .iter()
        .map(|p| norm(sub(*p, shrunk[0])))
        .fold(0.0, f64::max);
    if 2.0 * half <= 1e-8 * width {
        return Err(GeometryError::TooThin(format!(
            "floe thickness {thickness} m is only {} m more than twice the dilation radius {r} m: the core would be \
             flat (a floe cannot be thinner than twice the dilation radius)",
            thickness - 2.0 * r
        )));
    }
    let points: Vec<Point3<f64>> = [-half, half]
        .iter()
        .flat_map(|&z| shrunk.iter().map(move |p| Point3::new(p[0], p[1], z)))
        .collect();
    ConvexCore::from_points(&points)
}

/// Core of a box of outer size `size` (full edge lengths along x, y, z, m) centred at the
/// origin, whose shape dilated by `dilation_radius` has that outer size: core half-extents
/// size/2 − r.
///
/// Errors: a size or the radius not finite, a size ≤ 0 or the radius < 0
/// ([`GeometryError::InvalidValue`]); a size ≤ 2r ([`GeometryError::TooThin`]).
pub fn box_core(size: Vector3<f64>, dilation_radius: f64) -> Result<ConvexCore, GeometryError> {
    let r = dilation_radius;
    if !(r.is_finite() && r >= 0.0) {
        return Err(GeometryError::InvalidValue(format!(
            "dilation radius must be finite and ≥ 0, got {r}"
        )));
    }
    for (axis, &s) in ["x", "y", "z"].iter().zip(size.iter()) {
        if !(s.is_finite() && s > 0.0) {
            return Err(GeometryError::InvalidValue(format!(
                "box size along {axis} must be finite and > 0, got {s}"
            )));
        }
        if s <= 2.0 * r {
            return Err(GeometryError::TooThin(format!(
                "box size along {axis} is {s} m ≤ 2 × dilation radius {r} m: a box cannot be thinner than twice the \
                 dilation radius"
            )));
        }
    }
    let half = 0.5 * size - Vector3::repeat(r);
    let points: Vec<Point3<f64>> = (0..8)
        .map(|corner| {
            let sign = |bit: i32| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
            Point3::new(sign(0) * half.x, sign(1) * half.y, sign(2) * half.z)
        })
        .collect();
    ConvexCore::from_points(&points)
}

type P2 = [f64; 2];

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}

fn signed_area(polygon: &[P2]) -> f64 {
    let n = polygon.len();
    0.5 * (0..n)
        .map(|i| cross(polygon[i], polygon[(i + 1) % n]))
        .sum::<f64>()
}

/// Validates the planform and shrinks it by r; returns the shrunk polygon, counter-clockwise.
fn shrunk_planform(planform: &[P2], r: f64) -> Result<Vec<P2>, GeometryError> {
    let n = planform.len();
    if n < 3 {
        return Err(GeometryError::Degenerate(format!(
            "a planform polygon needs at least 3 points, got {n}"
        )));
    }
    if let Some(index) = planform
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(GeometryError::NonFinite { index });
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in planform {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = norm(sub(hi, lo));
    let tolerance = PLANFORM_TOLERANCE * extent;
    for i in 0..n {
        for j in (i + 1)..n {
            if norm(sub(planform[i], planform[j])) <= tolerance {
                return Err(GeometryError::Degenerate(format!(
                    "planform points {i} and {j} coincide (a closed polygon must not repeat its first point)"
                )));
            }
        }
    }
    let area = signed_area(planform);
    if area.abs() <= tolerance * extent {
        return Err(GeometryError::Degenerate(format!(
            "the planform points are collinear: the polygon has zero area ({area} m²)"
        )));
    }
    // Work counter-clockwise, remembering the caller's indices.
    let order: Vec<usize> = if area > 0.0 {
        (0..n).collect()
    } else {
        (0..n).rev().collect()
    };
    let polygon: Vec<P2> = order.iter().map(|&i| planform[i]).collect();

    // Convexity: every turn left (or straight), and the turns add up to one full turn.
    let mut corners: Vec<usize> = Vec::with_capacity(n);
    let mut turning = 0.0;
    for i in 0..n {
        let (prev, here, next) = (polygon[(i + n - 1) % n], polygon[i], polygon[(i + 1) % n]);
        let (a, b) = (sub(here, prev), sub(next, here));
        let turn = cross(a, b);
        let scale = norm(a) * norm(b);
        if turn < -PLANFORM_TOLERANCE * scale {
            return Err(GeometryError::NonConvex { index: order[i] });
        }
        turning += turn.atan2(a[0] * b[0] + a[1] * b[1]);
        if turning > 2.0 * std::f64::consts::PI + 1e-6 {
            return Err(GeometryError::NonConvex { index: order[i] });
        }
        if turn > PLANFORM_TOLERANCE * scale {
            corners.push(i);
        }
    }
    if (turning - 2.0 * std::f64::consts::PI).abs() > 1e-6 || corners.len() < 3 {
        return Err(GeometryError::NonConvex { index: order[0] });
    }
    if r == 0.0 {
        return Ok(corners.iter().map(|&i| polygon[i]).collect());
    }

    // Offset the edge lines between true corners inwards by r; consecutive lines meet at
    // q = p + r (n_a + n_b) / (1 + n_a·n_b), n the inward unit normals.
    let m = corners.len();
    let inward: Vec<P2> = (0..m)
        .map(|k| {
            let e = sub(polygon[corners[(k + 1) % m]], polygon[corners[k]]);
            let l = norm(e);
            [-e[1] / l, e[0] / l]
        })
        .collect();
    let shrunk: Vec<P2> = (0..m)
        .map(|k| {
            let (na, nb) = (inward[(k + m - 1) % m], inward[k]);
            let s = r / (1.0 + na[0] * nb[0] + na[1] * nb[1]);
            let p = polygon[corners[k]];
            [p[0] + s * (na[0] + nb[0]), p[1] + s * (na[1] + nb[1])]
        })
        .collect();
    if offset_region_area(&polygon, &inward, &corners, r) <= tolerance * extent {
        return Err(GeometryError::TooThin(format!(
            "the planform's inradius is ≤ the dilation radius {r} m: nothing is left when it is shrunk by r"
        )));
    }
    for k in 0..m {
        let original = sub(polygon[corners[(k + 1) % m]], polygon[corners[k]]);
        let moved = sub(shrunk[(k + 1) % m], shrunk[k]);
        let kept = (moved[0] * original[0] + moved[1] * original[1]) / norm(original);
        if kept <= tolerance {
            let (i, j) = (order[corners[k]], order[corners[(k + 1) % m]]);
            return Err(GeometryError::TooThin(format!(
                "planform edge {i}–{j} (length {:.6} m) vanishes when the planform is shrunk by the dilation \
                 radius {r} m: the polygon is too small there for that radius",
                norm(original)
            )));
        }
    }
    Ok(shrunk)
}

/// Area of the polygon clipped by every offset half-plane n·x ≥ n·p + r (its inner
/// parallel set), m²; 0 when empty.
fn offset_region_area(polygon: &[P2], inward: &[P2], corners: &[usize], r: f64) -> f64 {
    let mut region: Vec<P2> = corners.iter().map(|&i| polygon[i]).collect();
    for (k, n) in inward.iter().enumerate() {
        let p = polygon[corners[k]];
        let level = n[0] * p[0] + n[1] * p[1] + r;
        let side = |x: P2| n[0] * x[0] + n[1] * x[1] - level;
        let mut clipped = Vec::with_capacity(region.len() + 1);
        for i in 0..region.len() {
            let (a, b) = (region[i], region[(i + 1) % region.len()]);
            let (sa, sb) = (side(a), side(b));
            if sa >= 0.0 {
                clipped.push(a);
            }
            if (sa >= 0.0) != (sb >= 0.0) {
                let t = sa / (sa - sb);
                clipped.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        if clipped.len() < 3 {
            return 0.0;
        }
        region = clipped;
    }
    signed_area(&region)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_shrinks_by_r() {
        let core =
            floe_prism_core(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], 1.0, 0.25).unwrap();
        assert_eq!(core.vertices.len(), 8);
        for v in &core.vertices {
            assert!((v.x - 0.25).abs() < 1e-12 || (v.x - 1.75).abs() < 1e-12);
            assert!((v.z.abs() - 0.25).abs() < 1e-12);
        }
    }

    #[test]
    fn collinear_middle_points_are_accepted() {
        let core = floe_prism_core(
            &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
            1.0,
            0.1,
        )
        .unwrap();
        assert_eq!(core.vertices.len(), 8);
    }

    #[test]
    fn pentagram_is_not_convex() {
        let star: Vec<P2> = (0..5)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * (2 * k) as f64 / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(matches!(
            floe_prism_core(&star, 1.0, 0.0),
            Err(GeometryError::NonConvex { .. })
        ));
    }

    #[test]
    fn chamfer_shorter_than_the_radius_allows_is_too_thin() {
        let chamfered = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.99], [1.99, 2.0], [0.0, 2.0]];
        let err = floe_prism_core(&chamfered, 1.0, 0.2).unwrap_err();
        assert!(
            matches!(&err, GeometryError::TooThin(m) if m.contains("vanishes")),
            "{err}"
        );
        assert!(floe_prism_core(&chamfered, 1.0, 0.001).is_ok());
    }
}
