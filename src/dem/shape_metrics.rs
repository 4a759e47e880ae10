//! Surface descriptors of a clump template: surface area of the union, convexity
//! (volume over convex-hull volume) and true sphericity.

use super::shape::ClumpTemplate;
use nalgebra::Vector3;
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Debug, Serialize)]
pub struct ShapeMetrics {
    pub surface_area: f64,
    pub convex_hull_volume: f64,
    pub convexity: f64,
    pub sphericity: f64,
}

impl ShapeMetrics {
    pub fn of(t: &ClumpTemplate) -> Result<Self, String> {
        let surface_area = union_surface_area(t);
        let convex_hull_volume = hull_volume(t)?;
        let equal_volume_sphere_area = PI.powf(1.0 / 3.0) * (6.0 * t.volume).powf(2.0 / 3.0);
        Ok(Self {
            surface_area,
            convex_hull_volume,
            convexity: t.volume / convex_hull_volume,
            sphericity: equal_volume_sphere_area / surface_area,
        })
    }
}

/// Exposed area of each member (not inside another member), by an equal-area midpoint
/// grid over `(cos theta, phi)`, refined until it changes by less than 1e-5.
pub fn union_surface_area(t: &ClumpTemplate) -> f64 {
    let area_at = |n: usize| -> f64 {
        let mut total = 0.0;
        for (i, m) in t.members.iter().enumerate() {
            let mut exposed = 0usize;
            for a in 0..n {
                let u = -1.0 + (a as f64 + 0.5) * 2.0 / n as f64;
                let s = (1.0 - u * u).sqrt();
                for b in 0..n {
                    let phi = (b as f64 + 0.5) * 2.0 * PI / n as f64;
                    let p = m.offset + m.radius * Vector3::new(s * phi.cos(), s * phi.sin(), u);
                    let covered = t.members.iter().enumerate().any(|(j, o)| {
                        j != i && (p - o.offset).norm_squared() < o.radius * o.radius
                    });
                    if !covered {
                        exposed += 1;
                    }
                }
            }
            total += 4.0 * PI * m.radius * m.radius * exposed as f64 / (n * n) as f64;
        }
        total
    };
    let mut n = 128;
    let mut prev = area_at(n);
    loop {
        n *= 2;
        let next = area_at(n);
        if (next - prev).abs() < 1e-5 * next || n >= 2048 {
            return next;
        }
        prev = next;
    }
}

/// Convex hull of points spread evenly (Fibonacci lattice) on every member surface; the
/// hull of the samples converges to the true hull from below as the samples densify.
pub fn hull_volume(t: &ClumpTemplate) -> Result<f64, String> {
    let sample = |per_sphere: usize| -> Result<f64, String> {
        let golden = PI * (3.0 - 5f64.sqrt());
        let mut points = Vec::with_capacity(per_sphere * t.members.len());
        for m in &t.members {
            for k in 0..per_sphere {
                let z = 1.0 - (2.0 * k as f64 + 1.0) / per_sphere as f64;
                let s = (1.0 - z * z).sqrt();
                let phi = golden * k as f64;
                let p = m.offset + m.radius * Vector3::new(s * phi.cos(), s * phi.sin(), z);
                points.push([p.x, p.y, p.z]);
            }
        }
        let qh = qhull_enhanced::Qh::builder()
            .compute(true)
            .triangulate(true)
            .build_from_iter(points)
            .map_err(|e| format!("convex hull failed: {e:?}"))?;
        Ok(facet_volume(&qh))
    };
    let mut n = 4000;
    let mut prev = sample(n)?;
    loop {
        n *= 2;
        let next = sample(n)?;
        if (next - prev).abs() < 1e-4 * next || n >= 128_000 {
            return Ok(next);
        }
        prev = next;
    }
}

/// Volume of a triangulated 3D hull: the sum of the tetrahedra joining an interior point
/// (the vertices' centroid) to each simplicial facet.
fn facet_volume(qh: &qhull_enhanced::Qh) -> f64 {
    let facets: Vec<Vec<[f64; 3]>> = qh
        .facets()
        .map(|f| {
            f.vertices()
                .map(|vs| {
                    vs.iter()
                        .filter_map(|v| v.point().map(|p| [p[0], p[1], p[2]]))
                        .collect()
                })
                .unwrap_or_default()
        })
        .collect();
    let n: usize = facets.iter().map(|f| f.len()).sum();
    let mut c = [0.0; 3];
    for p in facets.iter().flatten() {
        for k in 0..3 {
            c[k] += p[k] / n as f64;
        }
    }
    let c = Vector3::from(c);
    let mut vol = 0.0f64;
    for f in &facets {
        let p0 = Vector3::from(f[0]) - c;
        for w in f[1..].windows(2) {
            let (p1, p2) = (Vector3::from(w[0]) - c, Vector3::from(w[1]) - c);
            vol += p0.dot(&p1.cross(&p2)).abs() / 6.0;
        }
    }
    vol
}
