//! A potential particle ready for the kernel: its shape in its principal frame, its mass
//! properties, and the clump template of tracking points that stands for it in `World`
//! (poses, the body's mass and inertia, the measurements' "spheres").
//!
//! Tracking points: the study's grain keeps the clump's four sphere centres (the vertices of
//! its tetrahedron). Each gets the radius that makes its sphere reach the particle's surface
//! along the point's own direction, so that `centre + radius` is the grain's extent there:
//! the circumscribed radius (the outer-surface grid, the loss criterion) and the highest
//! surface point (the JGS method) come out as the potential particle's, 5.09e-3 m, not the
//! clump's 5e-3 m. The body volume is the particle's own, not the union of the four spheres.

use super::mass::PotentialMass;
use super::shape::{PotentialError, PotentialShape};
use crate::dem::shape::{ClumpTemplate, MemberSphere};
use nalgebra::{SymmetricEigen, UnitQuaternion, Vector3};

#[derive(Clone, Debug)]
pub struct PotentialGrain {
    pub shape: PotentialShape,
    pub mass: PotentialMass,
    pub template: ClumpTemplate,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GrainError {
    #[error(transparent)]
    Shape(#[from] PotentialError),
    #[error(
        "the centre of mass is {offset:e} m off the shape's origin: only shapes centred on their origin are supported"
    )]
    OffCentre { offset: f64 },
    #[error(
        "the principal frame of `{0}` is not aligned with its axes: only isotropic or axis-aligned shapes are supported"
    )]
    Unaligned(String),
}

impl PotentialGrain {
    /// The grain of `shape` tracked by `points` (particle frame; a point at the origin if empty).
    pub fn new(shape: PotentialShape, points: &[Vector3<f64>]) -> Result<Self, GrainError> {
        let mass = PotentialMass::of(&shape);
        let offset = mass.center_of_mass.norm();
        if offset > 1e-6 * mass.bounding_radius {
            return Err(GrainError::OffCentre { offset });
        }
        let i = mass.inertia_per_density;
        let eig = SymmetricEigen::new(i);
        let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
        let off = i[(0, 1)].abs() + i[(0, 2)].abs() + i[(1, 2)].abs();
        // The quadrature leaves ~1e-6 of noise: below that the tensor is isotropic.
        let isotropic = hi - lo <= 1e-5 * hi;
        if !isotropic && off > 1e-6 * hi {
            return Err(GrainError::Unaligned(shape.name.clone()));
        }
        let principal = if isotropic {
            Vector3::repeat(i.trace() / 3.0)
        } else {
            Vector3::new(i[(0, 0)], i[(1, 1)], i[(2, 2)])
        };
        let origin = [Vector3::zeros()];
        let points = if points.is_empty() {
            &origin[..]
        } else {
            points
        };
        let members = points
            .iter()
            .map(|p| {
                let dir = if p.norm() > 0.0 {
                    p.normalize()
                } else {
                    Vector3::z()
                };
                MemberSphere {
                    offset: *p,
                    radius: shape.ray_distance(&dir) - p.norm(),
                }
            })
            .collect();
        let template = ClumpTemplate {
            name: shape.name.clone(),
            members,
            volume: mass.volume,
            principal_inertia_per_density: principal,
            inertia_per_density: i,
            principal_axes: UnitQuaternion::identity(),
            center_of_mass: Vector3::zeros(),
            bounding_radius: mass.bounding_radius,
        };
        Ok(Self {
            shape,
            mass,
            template,
        })
    }

    /// The study's `jgs-tetra-pp`, tracked by the clump's four sphere centres.
    pub fn jgs_tetra_pp() -> Self {
        // Computed once per process (its mass properties integrate the shape on a grid).
        static GRAIN: std::sync::OnceLock<PotentialGrain> = std::sync::OnceLock::new();
        GRAIN
            .get_or_init(|| {
                let a = crate::dem::shape::JGS_CLUMP_RADIUS - crate::dem::shape::JGS_SPHERE_RADIUS;
                let points: Vec<_> = crate::dem::shape::jgs_tetra_directions()
                    .iter()
                    .map(|d| d * a)
                    .collect();
                Self::new(PotentialShape::jgs_tetra_pp(), &points)
                    .expect("the study's grain is valid")
            })
            .clone()
    }

    /// A sphere of radius `big_r` as a potential particle (`k = 1`), tracked by its centre.
    pub fn sphere(big_r: f64) -> Self {
        let shape = PotentialShape::new("pp-sphere", &[], big_r, big_r, 1.0)
            .expect("a sphere is a valid potential particle");
        Self::new(shape, &[]).expect("a sphere is centred")
    }
}
