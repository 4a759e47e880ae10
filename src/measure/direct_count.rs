//! Two checks of a box sample's void ratio that share nothing with the sub-volume method
//! (docs/physics.md#void-ratio): the solid fraction of central cubes counted point by point
//! against the union of member spheres, and the volume under the sample's mean surface
//! height.

use super::error::MeasureError;
use super::particles::{SphereGrid, bodies_aabb};
use super::snapshot::{Body, Device, Snapshot};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Points per chunk of the count: each chunk has its own seed, so the count does not depend on
/// the number of threads.
const CHUNK: usize = 10_000;

/// The count in one central cube.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CubeCount {
    pub width_m: f64,
    pub points: usize,
    pub solid_fraction: f64,
    /// `1 / solid_fraction - 1`.
    pub void_ratio: f64,
    /// One standard error of `void_ratio` from the binomial count.
    pub void_ratio_se: f64,
}

/// Both checks on one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossCheck {
    pub cubes: Vec<CubeCount>,
    /// Mean over columns one grain wide of the highest member sphere's top, above the floor.
    pub surface_height_m: Option<f64>,
    /// `A_base * surface_height / V_solids - 1`.
    pub void_ratio_height: Option<f64>,
    /// Why a check has no value (a cube wider than the sample, an axisymmetric sample).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<String>,
}

/// The cube widths used when none are given: 0.4, 0.6 and 0.8 of the sample's smallest
/// extent.
pub fn default_widths(bodies: &[Body]) -> Vec<f64> {
    let e = bodies_aabb(bodies).extent();
    let smallest = e.x.min(e.y).min(e.z);
    [0.4, 0.6, 0.8].iter().map(|f| f * smallest).collect()
}

/// Solid fraction of a cube of side `width` centred on the sample's bounding box, from
/// `points` uniform points tested against every member sphere (overlaps counted once).
pub fn central_cube_count(
    bodies: &[Body],
    width: f64,
    points: usize,
    seed: u64,
) -> Result<CubeCount, MeasureError> {
    if bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    let bounds = bodies_aabb(bodies);
    let ext = bounds.extent();
    if !(width > 0.0 && width <= ext.x.min(ext.y).min(ext.z)) || points == 0 {
        return Err(MeasureError::Geometry {
            method: "central cube count",
            reason: format!(
                "cube width {width} m must be positive and within the sample's smallest extent \
                 {:.4} m, with at least one point (got {points})",
                ext.x.min(ext.y).min(ext.z)
            ),
        });
    }
    let centre = Point3::from((bounds.min.coords + bounds.max.coords) * 0.5);
    let corner = centre - Vector3::repeat(0.5 * width);
    let grid = SphereGrid::new(bodies);
    let chunks = points.div_ceil(CHUNK);
    let inside: usize = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (c as u64).wrapping_mul(0x9E37_79B9));
            let n = CHUNK.min(points - c * CHUNK);
            (0..n)
                .filter(|_| {
                    let u: [f64; 3] = std::array::from_fn(|_| rng.random());
                    grid.contains(&(corner + Vector3::from(u) * width))
                })
                .count()
        })
        .sum();
    let f = inside as f64 / points as f64;
    if inside == 0 {
        return Err(MeasureError::Undefined {
            what: "central cube void ratio",
            reason: format!("none of {points} points fell inside a grain"),
        });
    }
    let se_f = (f * (1.0 - f) / points as f64).sqrt();
    Ok(CubeCount {
        width_m: width,
        points,
        solid_fraction: f,
        void_ratio: 1.0 / f - 1.0,
        void_ratio_se: se_f / (f * f),
    })
}

/// Mean height of the sample's top surface above its lowest point: the highest sphere top in
/// each column one grain diameter wide (by member-sphere centre), averaged over the columns
/// that hold a sphere.
pub fn surface_height(bodies: &[Body], grain_diameter: f64) -> Result<f64, MeasureError> {
    if bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    let bounds = bodies_aabb(bodies);
    let ext = bounds.extent();
    let nx = ((ext.x / grain_diameter).floor() as usize).max(1);
    let ny = ((ext.y / grain_diameter).floor() as usize).max(1);
    let mut top = vec![f64::NEG_INFINITY; nx * ny];
    for s in bodies.iter().flat_map(|b| &b.spheres) {
        let i = (((s.center.x - bounds.min.x) / ext.x * nx as f64) as usize).min(nx - 1);
        let j = (((s.center.y - bounds.min.y) / ext.y * ny as f64) as usize).min(ny - 1);
        let t = &mut top[j * nx + i];
        *t = t.max(s.center.z + s.radius);
    }
    let filled: Vec<f64> = top.into_iter().filter(|t| t.is_finite()).collect();
    Ok(filled.iter().sum::<f64>() / filled.len() as f64 - bounds.min.z)
}

/// Both checks: a count in each cube of `widths` (the default widths if empty) and, for a
/// box sample, the void ratio under the mean surface height.
pub fn cross_check(snapshot: &Snapshot, widths: &[f64], points: usize, seed: u64) -> CrossCheck {
    let bodies = &snapshot.bodies;
    let widths = if widths.is_empty() {
        default_widths(bodies)
    } else {
        widths.to_vec()
    };
    let mut errors = Vec::new();
    let mut cubes = Vec::new();
    for &w in &widths {
        match central_cube_count(bodies, w, points, seed) {
            Ok(c) => cubes.push(c),
            Err(err) => errors.push(err.to_string()),
        }
    }
    let height = match snapshot.device {
        Device::PlaneStrain { .. } => surface_height(bodies, snapshot.grain_diameter),
        Device::Axisymmetric { .. } => Err(MeasureError::Undefined {
            what: "void ratio from the sample's height",
            reason: "it is for box-shaped samples; the axisymmetric sample is a cylinder".into(),
        }),
    };
    let solid: f64 = bodies.iter().map(|b| b.volume).sum();
    let e = bodies_aabb(bodies).extent();
    match height {
        Ok(h) => CrossCheck {
            cubes,
            surface_height_m: Some(h),
            void_ratio_height: Some(e.x * e.y * h / solid - 1.0),
            errors,
        },
        Err(err) => {
            errors.push(err.to_string());
            CrossCheck {
                cubes,
                surface_height_m: None,
                void_ratio_height: None,
                errors,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::snapshot::Sphere;
    use std::f64::consts::PI;

    /// A simple cubic lattice of touching spheres of radius `r`, `n` a side: solid fraction
    /// exactly pi/6 in any cube made of whole lattice cells.
    fn lattice(n: usize, r: f64) -> Vec<Body> {
        let mut out = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let c = Point3::new(
                        r * (2 * i + 1) as f64,
                        r * (2 * j + 1) as f64,
                        r * (2 * k + 1) as f64,
                    );
                    out.push(Body {
                        id: out.len() as u32,
                        center: c,
                        mass: 1.0,
                        volume: 4.0 / 3.0 * PI * r.powi(3),
                        spheres: vec![Sphere {
                            center: c,
                            radius: r,
                        }],
                    });
                }
            }
        }
        out
    }

    #[test]
    fn lattice_cube_count_gives_the_exact_packing_fraction() {
        // 10 a side, r 1 mm: the central 8 mm cube is 4 x 4 x 4 whole cells. 200,000 points
        // give a standard error of 0.004 on e; 4 of them is the tolerance.
        let bodies = lattice(10, 1e-3);
        let exact = 6.0 / PI - 1.0;
        let c = central_cube_count(&bodies, 8e-3, 200_000, 3).unwrap();
        assert!((c.void_ratio_se - 0.004).abs() < 0.001, "{c:?}");
        assert!(
            (c.void_ratio - exact).abs() < 4.0 * c.void_ratio_se,
            "{c:?}"
        );
    }

    #[test]
    fn lattice_height_gives_the_exact_packing_fraction() {
        // The lattice's top is flat and whole, so the height check is exact (no sampling).
        let bodies = lattice(6, 1e-3);
        let h = surface_height(&bodies, 2e-3).unwrap();
        assert!((h - 12e-3).abs() < 1e-12, "{h}");
        let snap = Snapshot {
            device: Device::PlaneStrain {
                l_par: 12e-3,
                w_par: 12e-3,
                h_par: 12e-3,
                ridge_height: 0.0,
            },
            gravity: Vector3::new(0.0, 0.0, -9.81),
            grain_diameter: 2e-3,
            bodies,
            contacts: vec![],
        };
        let check = cross_check(&snap, &[4e-3], 1_000, 1);
        let e = check.void_ratio_height.unwrap();
        assert!((e - (6.0 / PI - 1.0)).abs() < 1e-9, "{e}");
        assert_eq!(check.cubes.len(), 1);
    }

    #[test]
    fn count_is_deterministic_and_rejects_a_cube_larger_than_the_sample() {
        let bodies = lattice(5, 1e-3);
        let a = central_cube_count(&bodies, 4e-3, 25_000, 9).unwrap();
        let b = central_cube_count(&bodies, 4e-3, 25_000, 9).unwrap();
        assert_eq!(a, b);
        let err = central_cube_count(&bodies, 11e-3, 100, 9).unwrap_err();
        assert!(err.to_string().contains("cube width 0.011"), "{err}");
    }
}
