//! Merging the contacts of one body with several triangle elements of one structure.
//!
//! A floe pressed on a flat wall touches every triangle under it; a floe edge on a mesh edge
//! touches both triangles that share it. Evaluated one by one, the face law would be summed
//! over the pieces (√A is not additive) and shared features would be counted twice. So the
//! element contacts of one pair (body, structure) are grouped by plane: same normal within
//! [`MERGE_ANGLE`] and the same contact plane within the sum of the dilation radii. Each group
//! becomes one contact whose patch is the union of the pieces: face areas and line lengths
//! add up (the pieces of a triangulated plane are disjoint), overlaps are averaged with those
//! weights, and a point contact seen by several triangles counts once (the deepest).

use nalgebra::{Point3, Vector3};

use super::{ContactGeometry, FacePatch, LinePatch, Patch};

/// Largest angle between the normals of two element contacts merged into one, rad (2°:
/// coplanar triangles give equal normals to rounding, while the facets of a 32-sided pile
/// differ by 11°).
pub const MERGE_ANGLE: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// Whether contact `g` belongs to the group led by `lead` (normals oriented alike), with
/// `tolerance` the plane tolerance, m.
pub fn same_plane(lead: &ContactGeometry, g: &ContactGeometry, tolerance: f64) -> bool {
    lead.normal.dot(&g.normal) >= MERGE_ANGLE.cos()
        && lead.normal.dot(&(g.point - lead.point)).abs() <= tolerance
}

/// The union of a group of contacts with normals oriented alike.
pub fn merge(group: &[ContactGeometry]) -> ContactGeometry {
    let deepest = group
        .iter()
        .max_by(|a, b| a.overlap.total_cmp(&b.overlap))
        .expect("non-empty group");
    if group.len() == 1 {
        return *deepest;
    }
    let mut area = 0.0;
    let mut face_load = 0.0;
    let mut face_moment = Vector3::zeros();
    let mut flatness: f64 = 1.0;
    let mut deepest_edge: Option<LinePatch> = None;
    let mut length = 0.0;
    let mut line_load = 0.0;
    let mut line_moment = Vector3::zeros();
    let mut crossed_radius = f64::INFINITY;
    let mut point_radius: f64 = 0.0;
    for g in group {
        point_radius = point_radius.max(g.patch.point_radius);
        match (&g.patch.face, &g.patch.line) {
            (Some(face), _) => {
                let load = face.area * face.mean_overlap;
                area += face.area;
                face_load += load;
                face_moment += face.centroid.coords * load;
                flatness = flatness.min(face.flatness);
                if deepest_edge.is_none_or(|e| face.deepest_edge.mean_overlap > e.mean_overlap) {
                    deepest_edge = Some(face.deepest_edge);
                }
            }
            (None, Some(line)) => {
                let load = line.length * line.mean_overlap;
                length += line.length;
                line_load += load;
                line_moment += line.centroid.coords * load;
                crossed_radius = crossed_radius.min(line.crossed_radius);
            }
            (None, None) => {}
        }
    }
    let line = (line_load > 0.0).then(|| LinePatch {
        length,
        mean_overlap: line_load / length,
        crossed_radius,
        centroid: Point3::from(line_moment / line_load),
        direction: Vector3::zeros(),
    });
    // The deepest edge of the union: the deepest member edge joined by the pieces of the
    // same straight boundary edge in other members (parallel and on one line with it), so a
    // body edge split by triangle boundaries keeps its whole length.
    let deepest_edge = deepest_edge.map(|e0| {
        let tolerance = 1e-6 * (1.0 + e0.length);
        let (mut length, mut load, mut moment) = (0.0, 0.0, Vector3::zeros());
        for face in group.iter().filter_map(|g| g.patch.face.as_ref()) {
            let e = &face.deepest_edge;
            let offset = e.centroid - e0.centroid;
            let collinear = e0.direction != Vector3::zeros()
                && e.direction.dot(&e0.direction).abs() > MERGE_ANGLE.cos()
                && (offset - e0.direction * offset.dot(&e0.direction)).norm()
                    <= tolerance.max(1e-3 * e0.length)
                && (e.mean_overlap - e0.mean_overlap).abs() <= 0.02 * e0.mean_overlap;
            if collinear || std::ptr::eq(e, &e0) || e == &e0 {
                length += e.length;
                load += e.length * e.mean_overlap;
                moment += e.centroid.coords * (e.length * e.mean_overlap);
            }
        }
        if load > 0.0 {
            LinePatch {
                length,
                mean_overlap: load / length,
                centroid: Point3::from(moment / load),
                ..e0
            }
        } else {
            e0
        }
    });
    let face = (face_load > 0.0).then(|| FacePatch {
        area,
        mean_overlap: face_load / area,
        flatness,
        deepest_edge: deepest_edge.expect("faces have a deepest edge"),
        centroid: Point3::from(face_moment / face_load),
    });
    let patch = Patch {
        point_at: deepest.patch.point_at,
        point_radius,
        line: if face.is_some() {
            face.map(|f| f.deepest_edge)
        } else {
            line
        },
        face,
    };
    let point = face
        .map(|f| f.centroid)
        .or(line.map(|l| l.centroid))
        .unwrap_or(deepest.point);
    ContactGeometry {
        normal: deepest.normal,
        point,
        overlap: deepest.overlap,
        mode: deepest.mode,
        patch,
    }
}
