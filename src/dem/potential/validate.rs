//! Checks of a potential particle given as data (docs/physics.md#the-potential-particle):
//! the kernel's `f` assumes unit normals, positive `r`, `R`, `k` in `(0, 1]`, the origin
//! strictly inside every face, and faces that close around the origin. Each refusal names
//! the field (`planes[2].distance`) so that a user can find it in the file.
//!
//! Normals off unit length are refused, not normalised: a normal of length 0.9 in a file is
//! more likely a typo than an intent, and normalising it would move its face silently.
//! (`PotentialShape::new` normalises the planes code builds.)

use super::shape::PotentialShape;
use crate::dem::min_box::plane_basis;
use nalgebra::Vector3;

/// How far a normal's length may be from 1.
pub const UNIT_TOLERANCE: f64 = 1e-6;
/// Fewest planes that can bound a region in 3D.
pub const MIN_PLANES: usize = 4;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InvalidShape {
    #[error("{field} must be finite, got {value}")]
    NotFinite { field: String, value: f64 },
    #[error("{field} must be positive, got {value}")]
    NotPositive { field: String, value: f64 },
    #[error("k must lie in (0, 1], got {0}")]
    BadK(f64),
    #[error("a potential particle needs at least {MIN_PLANES} planes to bound a region, got {0}")]
    TooFewPlanes(usize),
    #[error(
        "planes[{index}].normal must be a unit vector (length within {UNIT_TOLERANCE:e} of 1), got length {length}"
    )]
    NotUnit { index: usize, length: f64 },
    #[error(
        "planes[{index}].distance must be positive, so that the origin lies strictly inside the particle, got {distance}"
    )]
    OriginNotInside { index: usize, distance: f64 },
    #[error(
        "the planes do not bound a region: along ({:.4}, {:.4}, {:.4}) no plane faces outward (n_i . u <= 0 for every plane), so their normals do not positively span 3D space",
        direction[0], direction[1], direction[2]
    )]
    Unbounded { direction: [f64; 3] },
}

impl PotentialShape {
    /// Refuses a shape the kernel cannot use, naming the first offending field.
    pub fn validate(&self) -> Result<(), InvalidShape> {
        for (field, value) in [("r", self.r), ("R", self.big_r), ("k", self.k)] {
            finite(field.into(), value)?;
        }
        for (i, p) in self.planes.iter().enumerate() {
            for (c, value) in p.normal.iter().enumerate() {
                finite(format!("planes[{i}].normal[{c}]"), *value)?;
            }
            finite(format!("planes[{i}].distance"), p.distance)?;
        }
        for (field, value) in [("r", self.r), ("R", self.big_r)] {
            if value <= 0.0 {
                return Err(InvalidShape::NotPositive {
                    field: field.into(),
                    value,
                });
            }
        }
        if !(self.k > 0.0 && self.k <= 1.0) {
            return Err(InvalidShape::BadK(self.k));
        }
        if self.planes.len() < MIN_PLANES {
            return Err(InvalidShape::TooFewPlanes(self.planes.len()));
        }
        for (index, p) in self.planes.iter().enumerate() {
            let length = p.normal.norm();
            if (length - 1.0).abs() > UNIT_TOLERANCE {
                return Err(InvalidShape::NotUnit { index, length });
            }
            if p.distance <= 0.0 {
                return Err(InvalidShape::OriginNotInside {
                    index,
                    distance: p.distance,
                });
            }
        }
        let normals: Vec<Vector3<f64>> = self.planes.iter().map(|p| p.normal).collect();
        match open_direction(&normals) {
            Some(u) => Err(InvalidShape::Unbounded {
                direction: [u.x, u.y, u.z],
            }),
            None => Ok(()),
        }
    }
}

fn finite(field: String, value: f64) -> Result<(), InvalidShape> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InvalidShape::NotFinite { field, value })
    }
}

/// A unit direction `u` with `n_i . u <= 0` for every normal, or `None` when there is none.
///
/// With all `d_i > 0` the faces bound a region exactly when no such `u` exists, that is
/// when the normals positively span 3D space, which holds exactly when the origin lies
/// strictly inside their convex hull (Gordan's alternative). The hull is Qhull's: a facet
/// `m . x + offset = 0` (outward `m`) with `offset >= -1e-12` has the origin on or beyond
/// it, and then `m . n_i <= -offset <= 1e-12` for every normal, so `m` is open. Normals in
/// one plane (no 3D hull) leave that plane's normal open.
fn open_direction(normals: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    let built = qhull_enhanced::Qh::builder()
        .compute(true)
        .build_from_iter(normals.iter().map(|n| [n.x, n.y, n.z]));
    let Ok(qh) = built else {
        return Some(flat_normal(normals));
    };
    qh.facets().filter(|f| f.offset() >= -1e-12).find_map(|f| {
        f.normal()
            .map(|m| Vector3::new(m[0], m[1], m[2]).normalize())
    })
}

/// The normal of the plane (through the origin) holding every `n_i`; for normals all along
/// one line, any direction across it.
fn flat_normal(normals: &[Vector3<f64>]) -> Vector3<f64> {
    let first = normals[0];
    normals
        .iter()
        .map(|n| first.cross(n))
        .find(|c| c.norm() > 1e-9)
        .map(|c| c.normalize())
        .unwrap_or_else(|| plane_basis(&first).0)
}
