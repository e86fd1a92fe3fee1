//! Domain boundaries in x and y (physics §9, `bound_type`).
//!
//! - Rigid and elastic walls (bound_type 1 and 2) are four kinematic wall bodies around the
//!   region, made by [`wall_boxes`]; the caller gives them a stiff material (rigid) or the
//!   ice's (elastic) and the ordinary contact laws apply, so wall loads come for free.
//! - Periodic (3): positions of dynamic bodies are wrapped into the region after each drift,
//!   and bodies near a seam meet the images of bodies across it: contacts carry the image
//!   offset, so a contact straddling the seam is the same computation as one away from it.
//! - Free (4): a dynamic body whose centroid leaves the region is removed (it stops, takes no
//!   part in contacts, and its removal is recorded with the time).
//!
//! The water depth bounds the domain below (a sea-bed body, also from [`wall_boxes`]).

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// How the region's sides behave.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryKind {
    /// Stiff walls (bound_type 1).
    Rigid,
    /// Walls with the ice stiffness (bound_type 2).
    Elastic,
    /// Periodic in x and y (bound_type 3).
    Periodic,
    /// Open: bodies that leave are removed (bound_type 4).
    Free,
}

/// The domain's sides: a rectangle in x and y.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// Behaviour of the sides.
    pub kind: BoundaryKind,
    /// Lower and upper corners (x, y) of the region, m.
    pub region: [[f64; 2]; 2],
}

impl Boundary {
    /// Region size (Lx, Ly), m.
    pub fn size(&self) -> [f64; 2] {
        [
            self.region[1][0] - self.region[0][0],
            self.region[1][1] - self.region[0][1],
        ]
    }

    /// An error message if the region is empty or not finite.
    pub fn validate(&self) -> Result<(), String> {
        let [lx, ly] = self.size();
        if !(lx.is_finite() && ly.is_finite() && lx > 0.0 && ly > 0.0) {
            return Err(format!(
                "boundary.region must have its second corner above and right of the first, got {:?}",
                self.region
            ));
        }
        Ok(())
    }

    /// Whether (x, y) lies inside the region (closed at the low sides, open at the high).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        p.x >= self.region[0][0]
            && p.x < self.region[1][0]
            && p.y >= self.region[0][1]
            && p.y < self.region[1][1]
    }

    /// `p` wrapped into the region in x and y (periodic), keeping z.
    pub fn wrap(&self, p: &Point3<f64>) -> Point3<f64> {
        let [lx, ly] = self.size();
        let wrap1 = |v: f64, lo: f64, l: f64| {
            let w = v - l * ((v - lo) / l).floor();
            // Rounding can put w at lo + l exactly: keep it inside [lo, lo + l).
            if w >= lo + l {
                lo
            } else {
                w
            }
        };
        Point3::new(
            wrap1(p.x, self.region[0][0], lx),
            wrap1(p.y, self.region[0][1], ly),
            p.z,
        )
    }

    /// World offset of image (ix, iy), m.
    pub fn image_offset(&self, image: [i8; 2]) -> Vector3<f64> {
        let [lx, ly] = self.size();
        Vector3::new(f64::from(image[0]) * lx, f64::from(image[1]) * ly, 0.0)
    }
}

/// Centre and outer size of the four wall boxes (each `thickness` thick, outside the region,
/// spanning z from `bottom` to `top`, overlapping at the corners) and, when `sea_bed` is
/// given (the depth, m), of a sea-bed box under the region whose top is at z = −depth.
pub fn wall_boxes(
    region: [[f64; 2]; 2],
    bottom: f64,
    top: f64,
    thickness: f64,
    sea_bed: Option<f64>,
) -> Vec<(Point3<f64>, Vector3<f64>)> {
    let ([x0, y0], [x1, y1]) = (region[0], region[1]);
    let (zc, h) = (0.5 * (bottom + top), top - bottom);
    let (lx, ly) = (x1 - x0 + 2.0 * thickness, y1 - y0 + 2.0 * thickness);
    let mut boxes = vec![
        (
            Point3::new(x0 - 0.5 * thickness, 0.5 * (y0 + y1), zc),
            Vector3::new(thickness, ly, h),
        ),
        (
            Point3::new(x1 + 0.5 * thickness, 0.5 * (y0 + y1), zc),
            Vector3::new(thickness, ly, h),
        ),
        (
            Point3::new(0.5 * (x0 + x1), y0 - 0.5 * thickness, zc),
            Vector3::new(lx, thickness, h),
        ),
        (
            Point3::new(0.5 * (x0 + x1), y1 + 0.5 * thickness, zc),
            Vector3::new(lx, thickness, h),
        ),
    ];
    if let Some(depth) = sea_bed {
        boxes.push((
            Point3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), -depth - 0.5 * thickness),
            Vector3::new(lx, ly, thickness),
        ));
    }
    boxes
}
