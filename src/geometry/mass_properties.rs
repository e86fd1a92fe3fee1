//! Mass properties of dilated solids: volume, centroid and inertia of a convex core dilated
//! by a sphere (physics §1).
//!
//! # Method
//!
//! The dilated solid K ⊕ B_r is cut, without overlap and without gaps, into pieces whose
//! moments are known in closed form. The cut follows the nearest-point map onto the core:
//! a point outside the core belongs to the face, edge or vertex of the core that is
//! nearest to it.
//!
//! * **Core**: tetrahedra fanned from an interior point (the mean of the vertices) to the
//!   triangles of each face; ∫ x xᵀ dV of a tetrahedron is V/20 (Σ vᵢvᵢᵀ + s sᵀ), s = Σ vᵢ.
//! * **Face slabs**: each face polygon extruded by r along its outward normal n. For a face
//!   with area moments A, P₁ = ∫ p dA, P₂ = ∫ p pᵀ dA (triangles: A/12 (Σ vᵢvᵢᵀ + s sᵀ)):
//!   ∫ x xᵀ dV = r P₂ + r²/2 (P₁nᵀ + nP₁ᵀ) + r³/3 A nnᵀ.
//! * **Edge wedges**: a cylindrical wedge of radius r and length L about each edge, opening
//!   angle α = the exterior angle between the two face normals. Moments in local cylindrical
//!   coordinates (s along the edge, ρ, φ from the first face's normal) are integrated in
//!   closed form and rotated into the core frame.
//! * **Vertex sectors**: a spherical sector of radius r about each vertex over its normal
//!   cone Ω_v, the convex spherical polygon whose corners are the outward normals of the
//!   faces meeting at the vertex, in the counter-clockwise order of the faces around it.
//!   With dΩ the solid-angle element: volume r³/3 |Ω|, first moment r⁴/4 ∫ u dΩ, second
//!   moment r⁵/5 ∫ u uᵀ dΩ about the vertex. All three integrals are exact and closed form:
//!   |Ω| by fanning the polygon into spherical triangles (Van Oosterom–Strackee);
//!   ∫ u dΩ = ½ Σ_arcs θ m (the vector-area identity ∫ n dA = ½ ∮ x × dx, θ the arc length,
//!   m the unit normal of the arc's great circle); and, because x xᵀ − |x|² I/3 is a
//!   harmonic polynomial of degree 2 (so its surface Laplacian is −6 times itself),
//!   Green's theorem on the sphere gives ∫ u uᵀ dΩ = |Ω|/3 I + 1/6 Σ_arcs (m Uᵀ + U mᵀ),
//!   U = ∫_arc u ds = a sin θ + (m × a)(1 − cos θ), a the arc's start.
//!
//! The normal cones of the vertices tile the sphere (the Gauss map of a convex polyhedron),
//! so the vertex sectors together are one ball of radius r.
//!
//! # Accuracy and assumptions
//!
//! Every part is exact up to floating-point rounding (relative ~1e-14 for well-shaped cores);
//! no quadrature is involved. The core must be a closed convex polyhedron with outward face
//! normals and counter-clockwise face loops, as [`ConvexCore`] always builds it. Face normals
//! come from the hull's plane fit, so a face whose points are coplanar only to the hull's
//! tolerance (1e-9 of the extent) gives errors of that relative size. The volume returned is
//! the Steiner formula V = V_c + S_c r + M_c r² + (4/3)π r³ (the decomposition agrees with
//! it to rounding); the centroid and inertia come from the decomposition. Moments are
//! accumulated about the mean of the core's vertices, so a core far from its frame's origin
//! loses no accuracy. Cost: O(faces + edges + vertex–face incidences), about 10 µs for a
//! 16-vertex prism (measured, test profile).

use nalgebra::{Matrix3, Point3, Vector3};

use super::convex_core::any_perpendicular;
use super::ConvexCore;

/// Volume, centroid and inertia of a dilated solid of unit density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Volume, m³.
    pub volume: f64,
    /// Centroid in the core's frame, m.
    pub centroid: Point3<f64>,
    /// Inertia tensor about the centroid per unit density, m⁵.
    pub inertia: Matrix3<f64>,
}

/// Mass properties of `core` dilated by `dilation_radius` (m, ≥ 0; 0 gives the core alone).
///
/// Volume from the Steiner formula; centroid (in the frame `core` is given in) and inertia
/// ∫(|x|²I − x xᵀ) dV about the centroid, per unit density, from the exact decomposition
/// described in the [module documentation](self). A negative or non-finite radius is
/// treated as 0 (callers such as [`super::DilatedShape::new`] reject those first).
pub fn dilated_mass_properties(core: &ConvexCore, dilation_radius: f64) -> MassProperties {
    let r = if dilation_radius.is_finite() && dilation_radius > 0.0 {
        dilation_radius
    } else {
        0.0
    };
    let steiner = steiner_volume(core, r);
    let Some(reference) = vertex_mean(core) else {
        return MassProperties {
            volume: steiner,
            centroid: Point3::origin(),
            inertia: Matrix3::zeros(),
        };
    };
    let moments = decomposition_moments(core, r, &reference);
    let (centroid, inertia) = if moments.volume > 0.0 {
        let g = moments.first / moments.volume;
        let second = moments.second - moments.volume * g * g.transpose();
        let inertia = Matrix3::identity() * second.trace() - second;
        (reference + g, 0.5 * (inertia + inertia.transpose()))
    } else {
        (reference, Matrix3::zeros())
    };
    MassProperties {
        volume: steiner,
        centroid,
        inertia,
    }
}

/// Steiner formula V = V_c + S_c r + M_c r² + (4/3)π r³, m³.
fn steiner_volume(core: &ConvexCore, r: f64) -> f64 {
    core.volume()
        + core.surface_area() * r
        + core.mean_curvature_integral() * r * r
        + 4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

fn vertex_mean(core: &ConvexCore) -> Option<Point3<f64>> {
    if core.vertices.is_empty() {
        return None;
    }
    let sum = core
        .vertices
        .iter()
        .fold(Vector3::zeros(), |s, v| s + v.coords);
    Some(Point3::from(sum / core.vertices.len() as f64))
}

/// Zeroth, first and second moments of a solid about a reference point: ∫ dV, ∫ y dV,
/// ∫ y yᵀ dV with y = x − reference.
#[derive(Clone, Copy, Debug)]
struct Moments {
    volume: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl Moments {
    fn zero() -> Self {
        Self {
            volume: 0.0,
            first: Vector3::zeros(),
            second: Matrix3::zeros(),
        }
    }

    /// Adds a piece whose moments `volume`, `first`, `second` are about the point `at`
    /// (relative to the reference point).
    fn add_about(
        &mut self,
        at: &Vector3<f64>,
        volume: f64,
        first: &Vector3<f64>,
        second: &Matrix3<f64>,
    ) {
        self.volume += volume;
        self.first += volume * at + first;
        self.second +=
            volume * at * at.transpose() + at * first.transpose() + first * at.transpose() + second;
    }
}

/// The four parts of the decomposition, summed, about `reference`.
fn decomposition_moments(core: &ConvexCore, r: f64, reference: &Point3<f64>) -> Moments {
    let local: Vec<Vector3<f64>> = core.vertices.iter().map(|v| v - reference).collect();
    let mut total = Moments::zero();
    add_core(core, &local, &mut total);
    if r > 0.0 {
        add_face_slabs(core, &local, r, &mut total);
        add_edge_wedges(core, &local, r, &mut total);
        add_vertex_sectors(core, &local, r, &mut total);
    }
    total
}

/// Fan triangles (v₀, vᵢ, vᵢ₊₁) of a face loop, skipping bad indices.
fn face_triangles<'a>(
    loop_vertices: &'a [u32],
    local: &'a [Vector3<f64>],
) -> impl Iterator<Item = [Vector3<f64>; 3]> + 'a {
    let get = move |i: u32| local.get(i as usize).copied();
    let first = loop_vertices.first().and_then(|&i| get(i));
    loop_vertices
        .windows(2)
        .skip(1)
        .filter_map(move |w| Some([first?, get(w[0])?, get(w[1])?]))
}

/// Core: tetrahedra (reference point, triangle of a face), signed volumes.
fn add_core(core: &ConvexCore, local: &[Vector3<f64>], total: &mut Moments) {
    for face in &core.faces {
        for [a, b, c] in face_triangles(&face.vertices, local) {
            let volume = a.dot(&b.cross(&c)) / 6.0;
            let s = a + b + c;
            total.volume += volume;
            total.first += volume / 4.0 * s;
            total.second += volume / 20.0
                * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
        }
    }
}

/// Face slabs: each face polygon extruded by r along its outward normal.
fn add_face_slabs(core: &ConvexCore, local: &[Vector3<f64>], r: f64, total: &mut Moments) {
    for face in &core.faces {
        let n = face.normal;
        let (mut area, mut p1, mut p2) = (0.0, Vector3::zeros(), Matrix3::zeros());
        for [a, b, c] in face_triangles(&face.vertices, local) {
            let t = 0.5 * (b - a).cross(&(c - a)).dot(&n);
            let s = a + b + c;
            area += t;
            p1 += t / 3.0 * s;
            p2 += t / 12.0
                * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
        }
        total.volume += r * area;
        total.first += r * p1 + 0.5 * r * r * area * n;
        total.second += r * p2
            + 0.5 * r * r * (p1 * n.transpose() + n * p1.transpose())
            + r * r * r / 3.0 * area * n * n.transpose();
    }
}

/// Edge wedges: cylindrical wedges of radius r between the two faces' normals.
fn add_edge_wedges(core: &ConvexCore, local: &[Vector3<f64>], r: f64, total: &mut Moments) {
    for edge in &core.edges {
        let (Some(a), Some(b)) = (
            local.get(edge.vertices[0] as usize),
            local.get(edge.vertices[1] as usize),
        ) else {
            continue;
        };
        let (Some(f0), Some(f1)) = (
            core.faces.get(edge.faces[0] as usize),
            core.faces.get(edge.faces[1] as usize),
        ) else {
            continue;
        };
        let axis = b - a;
        let length = axis.norm();
        if length <= 0.0 {
            continue;
        }
        let t = axis / length;
        // Orthonormal frame (t, e1, e2): e1 along the first face's normal, e2 turning towards
        // the second face's normal.
        let e1 = f0.normal - f0.normal.dot(&t) * t;
        let e1_norm = e1.norm();
        let e1 = if e1_norm > 0.0 {
            e1 / e1_norm
        } else {
            any_perpendicular(&t)
        };
        let mut e2 = t.cross(&e1);
        if e2.dot(&f1.normal) < 0.0 {
            e2 = -e2;
        }
        let alpha = f0
            .normal
            .cross(&f1.normal)
            .norm()
            .atan2(f0.normal.dot(&f1.normal));
        let (sin_a, sin_2a) = (alpha.sin(), (2.0 * alpha).sin());
        let one_minus_cos = 2.0 * (0.5 * alpha).sin().powi(2);
        let (l, r2, r3, r4) = (length, r * r, r * r * r, r * r * r * r);

        // Local moments in (s, y1, y2) = (along t, along e1, along e2), about vertex a.
        let volume = l * alpha * r2 / 2.0;
        let q1 = Vector3::new(
            l * l / 2.0 * alpha * r2 / 2.0,
            l * r3 / 3.0 * sin_a,
            l * r3 / 3.0 * one_minus_cos,
        );
        let ss = l * l * l / 3.0 * alpha * r2 / 2.0;
        let s1 = l * l / 2.0 * r3 / 3.0 * sin_a;
        let s2 = l * l / 2.0 * r3 / 3.0 * one_minus_cos;
        let y11 = l * r4 / 4.0 * (alpha / 2.0 + sin_2a / 4.0);
        let y22 = l * r4 / 4.0 * (alpha / 2.0 - sin_2a / 4.0);
        let y12 = l * r4 / 4.0 * sin_a * sin_a / 2.0;
        let q2 = Matrix3::new(ss, s1, s2, s1, y11, y12, s2, y12, y22);

        let rot = Matrix3::from_columns(&[t, e1, e2]);
        total.add_about(a, volume, &(rot * q1), &(rot * q2 * rot.transpose()));
    }
}

/// Vertex sectors: spherical sectors of radius r over each vertex's normal cone.
fn add_vertex_sectors(core: &ConvexCore, local: &[Vector3<f64>], r: f64, total: &mut Moments) {
    let (r3, r4, r5) = (r * r * r, r * r * r * r, r * r * r * r * r);
    for (v, position) in local.iter().enumerate() {
        let normals: Vec<Vector3<f64>> = ordered_vertex_faces(core, v, position)
            .into_iter()
            .filter_map(|f| core.faces.get(f as usize).map(|face| face.normal))
            .collect();
        let Some(cone) = spherical_polygon_moments(&normals) else {
            continue;
        };
        total.add_about(
            position,
            r3 / 3.0 * cone.area,
            &(r4 / 4.0 * cone.first),
            &(r5 / 5.0 * cone.second),
        );
    }
}

/// The faces around vertex `v`, counter-clockwise seen from outside, by walking across the
/// edges: from a face, the next one is across its edge that arrives at `v`. Falls back to
/// sorting the normals by angle about the vertex's direction if the walk does not close.
fn ordered_vertex_faces(core: &ConvexCore, v: usize, position: &Vector3<f64>) -> Vec<u32> {
    let Some(around) = core.vertex_faces.get(v) else {
        return Vec::new();
    };
    if let Some(walk) = core.faces_around_vertex(v) {
        return walk;
    }
    // Fallback: the vertex's direction from the vertex mean (the local origin) is inside
    // the dual of its normal cone (n·d > 0 for all its faces), so the gnomonic projection of
    // the normals onto the plane ⟂ d is a convex polygon that keeps their order.
    let d = position.try_normalize(0.0).unwrap_or_else(Vector3::z);
    let u1 = any_perpendicular(&d);
    let u2 = d.cross(&u1);
    let projected: Vec<(u32, f64, f64)> = around
        .iter()
        .filter_map(|&f| {
            let n = core.faces.get(f as usize)?.normal;
            let h = n.dot(&d);
            (h > 0.0).then(|| (f, n.dot(&u1) / h, n.dot(&u2) / h))
        })
        .collect();
    if projected.is_empty() {
        return Vec::new();
    }
    let count = projected.len() as f64;
    let cx = projected.iter().map(|p| p.1).sum::<f64>() / count;
    let cy = projected.iter().map(|p| p.2).sum::<f64>() / count;
    let mut keyed: Vec<(f64, u32)> = projected
        .iter()
        .map(|p| ((p.2 - cy).atan2(p.1 - cx), p.0))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|k| k.1).collect()
}

/// |Ω|, ∫ u dΩ and ∫ u uᵀ dΩ over a convex spherical polygon.
struct ConeMoments {
    area: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

/// Exact moments of the convex spherical polygon with unit-vector corners `corners`,
/// counter-clockwise seen from outside the sphere. None for fewer than 3 corners.
fn spherical_polygon_moments(corners: &[Vector3<f64>]) -> Option<ConeMoments> {
    let k = corners.len();
    if k < 3 {
        return None;
    }
    // Area: fan of spherical triangles, tan(Ω/2) = a·(b×c) / (1 + a·b + b·c + c·a).
    let a = corners[0];
    let area: f64 = corners
        .windows(2)
        .skip(1)
        .map(|w| {
            let (b, c) = (w[0], w[1]);
            2.0 * a
                .dot(&b.cross(&c))
                .atan2(1.0 + a.dot(&b) + b.dot(&c) + c.dot(&a))
        })
        .sum();
    let mut first = Vector3::zeros();
    let mut boundary = Matrix3::zeros();
    for i in 0..k {
        let (p, q) = (corners[i], corners[(i + 1) % k]);
        let cross = p.cross(&q);
        let sin_theta = cross.norm();
        if sin_theta <= 0.0 {
            continue;
        }
        let theta = sin_theta.atan2(p.dot(&q));
        let m = cross / sin_theta;
        let w = m.cross(&p);
        let arc = p * theta.sin() + w * (2.0 * (0.5 * theta).sin().powi(2));
        first += 0.5 * theta * m;
        boundary += m * arc.transpose() + arc * m.transpose();
    }
    let second = Matrix3::identity() * (area / 3.0) + boundary / 6.0;
    Some(ConeMoments {
        area,
        first,
        second,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn points(p: &[[f64; 3]]) -> Vec<Point3<f64>> {
        p.iter().map(|c| Point3::new(c[0], c[1], c[2])).collect()
    }

    /// A skewed tetrahedron (sharp vertices with wide normal cones) off the origin.
    fn skew_tetrahedron() -> ConvexCore {
        ConvexCore::from_points(&points(&[
            [3.0, -1.0, 2.0],
            [4.2, -0.8, 2.1],
            [3.3, 0.5, 1.9],
            [3.6, -0.4, 3.4],
        ]))
        .unwrap()
    }

    /// A 12-point hull with faces of several sizes.
    fn irregular_hull() -> ConvexCore {
        ConvexCore::from_points(&points(&[
            [0.0, 0.0, 0.0],
            [1.3, 0.1, -0.2],
            [0.2, 1.1, 0.1],
            [-0.1, 0.2, 0.9],
            [1.1, 1.0, 0.8],
            [0.9, -0.3, 0.7],
            [-0.4, 0.8, 0.5],
            [0.6, 0.5, -0.5],
            [0.5, 1.3, 0.6],
            [1.4, 0.6, 0.3],
            [0.3, -0.2, 0.6],
            [0.7, 0.4, 1.1],
        ]))
        .unwrap()
    }

    #[test]
    fn spherical_octant_moments_are_exact() {
        // Reference: the octant x, y, z > 0 of the unit sphere: |Ω| = π/2, ∫u_x = π/4
        // (projected quarter disc), ∫u_x² = (4π/3)/8, ∫u_x u_y = (∫sin³θ dθ)(∫cosφ sinφ dφ) = 1/3.
        let cone = spherical_polygon_moments(&[Vector3::x(), Vector3::y(), Vector3::z()]).unwrap();
        assert!((cone.area - PI / 2.0).abs() < 1e-14);
        assert!((cone.first - Vector3::repeat(PI / 4.0)).norm() < 1e-14);
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { PI / 6.0 } else { 1.0 / 3.0 };
                assert!(
                    (cone.second[(i, j)] - expected).abs() < 1e-14,
                    "{i}{j}: {}",
                    cone.second[(i, j)]
                );
            }
        }
    }

    #[test]
    fn vertex_cones_tile_the_sphere_and_match_the_angle_defect() {
        // Reference: Gauss map of a convex polyhedron: Σ|Ω_v| = 4π, Σ∫u = 0, Σ∫uuᵀ = 4π/3 I;
        // |Ω_v| = 2π − Σ face angles at v (Descartes). Tolerance: rounding, 1e-12.
        for core in [skew_tetrahedron(), irregular_hull()] {
            let reference = vertex_mean(&core).unwrap();
            let (mut area, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
            for v in 0..core.vertices.len() {
                let position = core.vertices[v] - reference;
                let order = ordered_vertex_faces(&core, v, &position);
                assert_eq!(core.faces_around_vertex(v).unwrap(), order);
                let normals: Vec<_> = order
                    .iter()
                    .map(|&f| core.faces[f as usize].normal)
                    .collect();
                let cone = spherical_polygon_moments(&normals).unwrap();
                let mut defect = 2.0 * PI;
                for &f in &core.vertex_faces[v] {
                    let l = &core.faces[f as usize].vertices;
                    let at = l.iter().position(|&i| i as usize == v).unwrap();
                    let p =
                        core.vertices[l[(at + l.len() - 1) % l.len()] as usize] - core.vertices[v];
                    let q = core.vertices[l[(at + 1) % l.len()] as usize] - core.vertices[v];
                    defect -= p.angle(&q);
                }
                assert!(
                    (cone.area - defect).abs() < 1e-12,
                    "vertex {v}: {} vs {defect}",
                    cone.area
                );
                area += cone.area;
                first += cone.first;
                second += cone.second;
            }
            assert!((area - 4.0 * PI).abs() < 1e-12);
            assert!(first.norm() < 1e-12);
            assert!((second - Matrix3::identity() * (4.0 * PI / 3.0)).norm() < 1e-12);
        }
    }

    #[test]
    fn decomposition_volume_matches_steiner() {
        // Reference: Steiner formula from ConvexCore's own V_c, S_c, M_c; relative 1e-12.
        for core in [skew_tetrahedron(), irregular_hull()] {
            for r in [0.0, 0.01, 0.3, 2.0] {
                let reference = vertex_mean(&core).unwrap();
                let m = decomposition_moments(&core, r, &reference);
                let steiner = steiner_volume(&core, r);
                assert!(
                    ((m.volume - steiner) / steiner).abs() < 1e-12,
                    "r = {r}: {} vs {steiner}",
                    m.volume
                );
            }
        }
    }

    #[test]
    fn fallback_ordering_agrees_with_the_walk() {
        let core = irregular_hull();
        let reference = vertex_mean(&core).unwrap();
        let mut broken = core.clone();
        broken.vertex_edges.iter_mut().for_each(Vec::clear);
        for v in 0..core.vertices.len() {
            let position = core.vertices[v] - reference;
            let walk = ordered_vertex_faces(&core, v, &position);
            let sorted = ordered_vertex_faces(&broken, v, &position);
            // Same cyclic order.
            let shift = sorted.iter().position(|&f| f == walk[0]).unwrap();
            let rotated: Vec<u32> = sorted[shift..]
                .iter()
                .chain(&sorted[..shift])
                .copied()
                .collect();
            assert_eq!(rotated, walk, "vertex {v}");
        }
        let (a, b) = (
            dilated_mass_properties(&core, 0.2),
            dilated_mass_properties(&broken, 0.2),
        );
        assert!((a.inertia - b.inertia).norm() < 1e-12 * a.inertia.norm());
    }

    #[test]
    fn tiny_core_gives_a_ball() {
        // Reference: ball of radius r: V = 4/3 π r³, J = 2/5 V r² I. Tolerance 1e-5 (core size 1e-7).
        let core = ConvexCore::from_points(&points(&[
            [1.0, 2.0, 3.0],
            [1.0 + 1e-7, 2.0, 3.0],
            [1.0, 2.0 + 1e-7, 3.0],
            [1.0, 2.0, 3.0 + 1e-7],
        ]))
        .unwrap();
        let r = 0.7;
        let m = dilated_mass_properties(&core, r);
        let v = 4.0 / 3.0 * PI * r * r * r;
        assert!((m.volume / v - 1.0).abs() < 1e-5);
        assert!((m.centroid - Point3::new(1.0, 2.0, 3.0)).norm() < 1e-7);
        let j = 0.4 * v * r * r;
        assert!((m.inertia - Matrix3::identity() * j).norm() < 1e-5 * j);
    }

    /// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
    fn closest_on_triangle(
        p: Vector3<f64>,
        a: Vector3<f64>,
        b: Vector3<f64>,
        c: Vector3<f64>,
    ) -> Vector3<f64> {
        let (ab, ac, ap) = (b - a, c - a, p - a);
        let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        let bp = p - b;
        let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
        if d3 >= 0.0 && d4 <= d3 {
            return b;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return a + ab * (d1 / (d1 - d3));
        }
        let cp = p - c;
        let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
        if d6 >= 0.0 && d5 <= d6 {
            return c;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return a + ac * (d2 / (d2 - d6));
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
        }
        let denom = 1.0 / (va + vb + vc);
        a + ab * (vb * denom) + ac * (vc * denom)
    }

    #[test]
    fn skew_tetrahedron_matches_grid_integration() {
        // Reference: midpoint rule on a 3D grid (h = extent/110) over the bounding box of the
        // dilated tetrahedron; inside when the distance to the core (min over its four
        // triangles, 0 inside all face planes) ≤ r. Independent of the decomposition.
        // Tolerance: 0.5 % of the largest principal moment; centroid 1e-3 of the extent.
        let core = skew_tetrahedron();
        let tri: Vec<[Vector3<f64>; 3]> = core
            .faces
            .iter()
            .map(|f| {
                let v = |i: usize| core.vertices[f.vertices[i] as usize].coords;
                [v(0), v(1), v(2)]
            })
            .collect();
        let r = 0.35;
        let lo = core
            .vertices
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |s, v| s.inf(&v.coords))
            - Vector3::repeat(r);
        let hi = core
            .vertices
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |s, v| s.sup(&v.coords))
            + Vector3::repeat(r);
        let n = 110;
        let step = (hi - lo) / n as f64;
        let dv = step.x * step.y * step.z;
        let (mut vol, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let p = lo
                        + Vector3::new(
                            (i as f64 + 0.5) * step.x,
                            (j as f64 + 0.5) * step.y,
                            (k as f64 + 0.5) * step.z,
                        );
                    let inside_core = core.faces.iter().all(|f| f.normal.dot(&p) <= f.offset);
                    let inside = inside_core
                        || tri.iter().any(|t| {
                            (closest_on_triangle(p, t[0], t[1], t[2]) - p).norm_squared() <= r * r
                        });
                    if inside {
                        vol += dv;
                        first += dv * p;
                        second += dv * p * p.transpose();
                    }
                }
            }
        }
        let g = first / vol;
        let c = second - vol * g * g.transpose();
        let j_ref = Matrix3::identity() * c.trace() - c;
        let m = dilated_mass_properties(&core, r);
        let scale = j_ref.symmetric_eigenvalues().max();
        let err = (m.inertia - j_ref).abs().max() / scale;
        let extent = (hi - lo).norm();
        eprintln!(
            "skew tetrahedron r = {r}: volume rel err vs grid {:.2e}, inertia err {err:.2e} of λmax, centroid err \
             {:.2e} of extent",
            m.volume / vol - 1.0,
            (m.centroid.coords - g).norm() / extent
        );
        assert!(
            (m.volume / vol - 1.0).abs() < 5e-3,
            "volume {} vs grid {vol}",
            m.volume
        );
        assert!((m.centroid.coords - g).norm() < 1e-3 * extent);
        // Measured grid error 1.2e-4; 1e-3 is tighter than the 0.5 % acceptance bound.
        assert!(err < 1e-3, "inertia error {err}: {} vs {j_ref}", m.inertia);
    }
}
