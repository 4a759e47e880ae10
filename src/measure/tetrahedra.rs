//! The tetrahedra void-ratio method (docs/physics.md#void-ratio): Monte Carlo points drawn
//! uniformly in each Delaunay tetrahedron of the grain centres, tested against the grains.

use super::delaunay::{delaunay_tetrahedra, tetrahedron_volume};
use super::error::MeasureError;
use super::particles::SphereGrid;
use super::snapshot::Body;
use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Result of the tetrahedra method.
#[derive(Clone, Debug, PartialEq)]
pub struct TetrahedraResult {
    /// `(sum V_tet - sum V_solid) / sum V_solid`.
    pub void_ratio: f64,
    /// Standard error of the void ratio from the Monte Carlo sampling.
    pub void_ratio_mc_std: f64,
    pub total_volume: f64,
    pub solid_volume: f64,
    pub n_tetrahedra: usize,
    /// Flat tetrahedra dropped from Qhull's output.
    pub n_flat_dropped: usize,
    /// Local void ratio of each kept tetrahedron (infinite where no point hit a grain).
    pub local_void_ratios: Vec<f64>,
}

/// A point uniformly distributed in the tetrahedron, from three uniform numbers folded into
/// the unit simplex (Rocchini & Cignoni 2000, "Generating random points in a tetrahedron").
pub fn point_in_tetrahedron(v: &[Point3<f64>; 4], s: f64, t: f64, u: f64) -> Point3<f64> {
    let (mut s, mut t, mut u) = (s, t, u);
    if s + t > 1.0 {
        s = 1.0 - s;
        t = 1.0 - t;
    }
    if t + u > 1.0 {
        let tmp = u;
        u = 1.0 - s - t;
        t = 1.0 - tmp;
    } else if s + t + u > 1.0 {
        let tmp = u;
        u = s + t + u - 1.0;
        s = 1.0 - t - tmp;
    }
    v[0] + (v[1] - v[0]) * s + (v[2] - v[0]) * t + (v[3] - v[0]) * u
}

/// The tetrahedra void ratio on the Delaunay tetrahedralisation of the grain centres, with
/// `n_mc` points per tetrahedron. Tetrahedron `i` draws from ChaCha8 stream `i` of `seed`
/// and the sums run in tetrahedron order, so the result is the same for any thread count.
pub fn tetrahedra_void_ratio(
    bodies: &[Body],
    n_mc: usize,
    seed: u64,
) -> Result<TetrahedraResult, MeasureError> {
    if bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    if n_mc == 0 {
        return Err(MeasureError::Geometry {
            method: "tetrahedra void ratio",
            reason: "N_mc must be at least 1".into(),
        });
    }
    let centres: Vec<Point3<f64>> = bodies.iter().map(|b| b.center).collect();
    let (tets, n_flat_dropped) = delaunay_tetrahedra(&centres)?;
    let grid = SphereGrid::new(bodies);
    // (tetrahedron volume, solid volume estimate, its Monte Carlo variance)
    let per_tet: Vec<(f64, f64, f64)> = tets
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            let v = t.map(|k| centres[k]);
            let vol = tetrahedron_volume(&v);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(i as u64);
            let hits = (0..n_mc)
                .filter(|_| {
                    let p = point_in_tetrahedron(&v, rng.random(), rng.random(), rng.random());
                    grid.contains(&p)
                })
                .count();
            let frac = hits as f64 / n_mc as f64;
            (
                vol,
                vol * frac,
                vol * vol * frac * (1.0 - frac) / n_mc as f64,
            )
        })
        .collect();
    let total: f64 = per_tet.iter().map(|r| r.0).sum();
    let solid: f64 = per_tet.iter().map(|r| r.1).sum();
    let var: f64 = per_tet.iter().map(|r| r.2).sum();
    if solid <= 0.0 {
        return Err(MeasureError::Geometry {
            method: "tetrahedra void ratio",
            reason: "no Monte Carlo point fell inside a grain".into(),
        });
    }
    Ok(TetrahedraResult {
        void_ratio: (total - solid) / solid,
        void_ratio_mc_std: total / (solid * solid) * var.sqrt(),
        total_volume: total,
        solid_volume: solid,
        n_tetrahedra: tets.len(),
        n_flat_dropped,
        local_void_ratios: per_tet
            .iter()
            .map(|&(v, s, _)| if s > 0.0 { (v - s) / s } else { f64::INFINITY })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folded_points_are_uniform_in_the_tetrahedron() {
        // Corner tetrahedron of the unit cube: every point must lie inside, and the mean of
        // uniform points is the centroid (1/4, 1/4, 1/4). 200k points: the standard error of
        // each mean coordinate is about 0.19/sqrt(2e5) = 4e-4; tolerance 2e-3 (5 sigma).
        let v = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 200_000;
        let mut sum = nalgebra::Vector3::zeros();
        for _ in 0..n {
            let p = point_in_tetrahedron(&v, rng.random(), rng.random(), rng.random());
            assert!(
                p.x >= -1e-15 && p.y >= -1e-15 && p.z >= -1e-15 && p.x + p.y + p.z <= 1.0 + 1e-15
            );
            sum += p.coords;
        }
        let mean = sum / n as f64;
        for k in 0..3 {
            assert!((mean[k] - 0.25).abs() < 2e-3, "mean {mean}");
        }
    }
}
