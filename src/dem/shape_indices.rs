//! Zingg's form ratios of a grain from its minimal-volume bounding box
//! (docs/physics.md#shape-indices), as the SHAPE code (Angelidakis, Nadimi & Utili 2022)
//! computes them: sides `L >= I >= S`, elongation `I/L`, flatness `S/I`, aspect ratio `S/L`.
//!
//! A clump's extent along any direction is exact (`max_i(c_i . u + r_i) - min_i(c_i . u - r_i)`),
//! so its box is exact for the orientation the search finds ([`minimal_bounding_box_with`]).
//! A potential particle is searched on points of its surface and its box's six faces are
//! then placed exactly by maximising `x . u` over the surface.

pub use super::min_box::{OrientedBox, minimal_bounding_box, minimal_bounding_box_with};
use super::min_box::{plane_basis, point_extent, refine};
use super::potential::{PotentialGrain, PotentialShape};
use super::shape::ClumpTemplate;
use nalgebra::Vector3;
use serde::Serialize;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ShapeIndices {
    /// Sides of the minimal-volume bounding box, longest first: L >= I >= S, m.
    pub box_dims: [f64; 3],
    /// I / L.
    pub elongation: f64,
    /// S / I.
    pub flatness: f64,
    /// S / L.
    pub aspect_ratio: f64,
}

/// Surface samples per member sphere for a clump's candidate orientations.
const SAMPLES_PER_MEMBER: usize = 48;
/// Surface samples of a potential particle for its orientation search.
const POTENTIAL_SAMPLES: usize = 2000;
/// First rotation step (rad) of the potential particle's exact refinement: about the
/// orientation error left by the samples' spacing.
const REFINE_STEP: f64 = 0.01;

impl ShapeIndices {
    /// The indices of a box's sides (in any order).
    pub fn of_dims(dims: [f64; 3]) -> Self {
        let mut d = dims;
        d.sort_by(|a, b| b.total_cmp(a));
        let [l, i, s] = d;
        Self {
            box_dims: d,
            elongation: i / l,
            flatness: s / i,
            aspect_ratio: s / l,
        }
    }

    pub fn of_clump(t: &ClumpTemplate) -> Self {
        Self::of_dims(clump_box(t).dims)
    }

    pub fn of_potential(g: &PotentialGrain) -> Self {
        Self::of_dims(potential_box(&g.shape).dims)
    }
}

/// The minimal box of a clump, in its principal frame.
pub fn clump_box(t: &ClumpTemplate) -> OrientedBox {
    let mut samples = Vec::with_capacity(SAMPLES_PER_MEMBER * t.members.len());
    for m in &t.members {
        samples.extend(
            fibonacci_directions(SAMPLES_PER_MEMBER)
                .iter()
                .map(|u| m.offset + u * m.radius),
        );
    }
    minimal_bounding_box_with(&samples, |u| {
        t.members
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
                let c = m.offset.dot(u);
                (lo.min(c - m.radius), hi.max(c + m.radius))
            })
    })
}

/// The minimal box of a potential particle, in its frame: searched on surface points along
/// [`POTENTIAL_SAMPLES`] rays, then each face placed at the surface's exact support.
pub fn potential_box(shape: &PotentialShape) -> OrientedBox {
    let rays = fibonacci_directions(POTENTIAL_SAMPLES);
    let points: Vec<Vector3<f64>> = rays.iter().map(|u| u * shape.ray_distance(u)).collect();
    let sampled = minimal_bounding_box_with(&points, |u| point_extent(&points, u));
    let start = |u: &Vector3<f64>| {
        *points
            .iter()
            .max_by(|a, b| a.dot(u).total_cmp(&b.dot(u)))
            .expect("samples")
    };
    let exact = |u: &Vector3<f64>| {
        let hi = support(shape, u, &start(u));
        let lo = -support(shape, &-u, &start(&-u));
        (lo, hi)
    };
    refine(&sampled, &exact, REFINE_STEP, 1e-8)
}

/// `max x . u` over the surface of `shape`, by compass search on the ray direction from the
/// surface point `from`: the step halves from 0.04 rad to 1e-8 rad when no move gains
/// (the height is then within about `rho 1e-16` of the maximum).
/// The particle is strictly convex (`k > 0`), so the maximum is unique and the search,
/// on a smooth function of the direction, reaches it.
fn support(shape: &PotentialShape, u: &Vector3<f64>, from: &Vector3<f64>) -> f64 {
    let mut rho = from.norm();
    let mut v = from / rho;
    let mut best = rho * v.dot(u);
    let mut step = 0.04;
    while step > 1e-8 {
        let (p, q) = plane_basis(&v);
        let mut moved = false;
        for d in [p, -p, q, -q] {
            let trial = (v + d * step).normalize();
            let r = surface_distance(shape, &trial, rho);
            let h = r * trial.dot(u);
            if h > best {
                (v, rho, best, moved) = (trial, r, h, true);
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    best
}

/// Distance to the surface along the unit `v`, by Newton's method from above a nearby
/// distance `guess`: `t -> f(t v)` is convex, so Newton from a point where it is positive
/// decreases monotonically onto the root.
fn surface_distance(shape: &PotentialShape, v: &Vector3<f64>, guess: f64) -> f64 {
    let mut t = guess * 1.001;
    while shape.value(&(v * t)) < 0.0 {
        t *= 1.01;
    }
    for _ in 0..50 {
        let e = shape.eval(&(v * t));
        let next = t - e.f / e.grad.dot(v);
        if next.is_nan() || next >= t || t - next <= 1e-15 * t {
            return next.min(t);
        }
        t = next;
    }
    t
}

/// `n` unit vectors spread evenly over the sphere (a Fibonacci lattice).
fn fibonacci_directions(n: usize) -> Vec<Vector3<f64>> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let s = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            Vector3::new(s * phi.cos(), s * phi.sin(), z)
        })
        .collect()
}
