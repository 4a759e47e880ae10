//! The geometry of a touching contact, the same for every kind of pair, and the geometry
//! functions of spheres (docs/physics.md#contact-law). Potential particles have theirs in
//! `potential::contact` and `potential::wall_contact`.

use crate::dem::walls::Wall;
use nalgebra::Vector3;

/// Where and how deep two partners touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGeometry {
    /// Unit normal from the first partner toward the second (from the wall into the body).
    pub normal: Vector3<f64>,
    /// Overlap along the normal, m (> 0).
    pub overlap: f64,
    /// Contact point: the middle of the overlap.
    pub point: Vector3<f64>,
}

/// Two spheres whose centres are `d = p_j - p_i` apart with `dist2 = |d|^2 < (r_i + r_j)^2`
/// (the caller has tested that they touch: the test is the contact pass's first branch).
#[inline]
pub fn sphere_sphere(
    p_i: &Vector3<f64>,
    r_i: f64,
    r_j: f64,
    d: &Vector3<f64>,
    dist2: f64,
) -> ContactGeometry {
    let dist = dist2.sqrt();
    let normal = d / dist;
    let overlap = r_i + r_j - dist;
    ContactGeometry {
        normal,
        overlap,
        point: p_i + normal * (r_i - 0.5 * overlap),
    }
}

/// A sphere at `p` of radius `r` against a wall; `None` when apart (or the wall is off).
#[inline]
pub fn sphere_wall(wall: &Wall, p: &Vector3<f64>, r: f64) -> Option<ContactGeometry> {
    let touch = wall.touch(p, r)?;
    Some(ContactGeometry {
        normal: touch.normal,
        overlap: touch.overlap,
        point: p - touch.normal * (r - 0.5 * touch.overlap),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::walls::{Wall, WallShape};

    #[test]
    fn two_spheres_touch_at_the_middle_of_their_overlap() {
        let (pi, pj) = (Vector3::zeros(), Vector3::new(0.0, 0.0, 1.8e-3));
        let d = pj - pi;
        let g = sphere_sphere(&pi, 1e-3, 1e-3, &d, d.norm_squared());
        assert!((g.overlap - 0.2e-3).abs() < 1e-15);
        assert_eq!(g.normal, Vector3::z());
        assert!((g.point.z - 0.9e-3).abs() < 1e-15);
    }

    #[test]
    fn a_sphere_on_a_floor_touches_below_its_centre() {
        let floor = Wall::new(
            "floor",
            WallShape::Plane {
                normal: Vector3::z(),
            },
            Vector3::zeros(),
        );
        let g = sphere_wall(&floor, &Vector3::new(0.0, 0.0, 0.9e-3), 1e-3).expect("touching");
        assert!((g.overlap - 0.1e-3).abs() < 1e-15);
        assert!((g.point.z + 0.05e-3).abs() < 1e-15);
        assert!(sphere_wall(&floor, &Vector3::new(0.0, 0.0, 2e-3), 1e-3).is_none());
    }
}
