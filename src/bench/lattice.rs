//! Grains dropped from a loose simple-cubic lattice: the start of the benchmark packings
//! and of the verification scenes.

use crate::dem::World;
use nalgebra::{UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};

/// `per_side x per_side` sites a layer, `spacing` apart, the first layer at `z0`.
pub struct Lattice {
    pub per_side: usize,
    pub spacing: f64,
    pub z0: f64,
    /// Horizontal jitter of each site, m (uniform in `±jitter`; 0 for none).
    pub jitter: f64,
    /// Initial velocity components, m/s (uniform in `±speed`; 0 for rest).
    pub speed: f64,
}

impl Lattice {
    /// Adds `n` bodies of template 0 with density `rho` and random orientations drawn from
    /// `seed` (per grain: jitter, then orientation, then velocity).
    pub fn fill(&self, w: &mut World, n: usize, rho: f64, seed: u64) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let s = self.per_side;
        for k in 0..n {
            let (i, j, h) = (k % s, (k / s) % s, k / (s * s));
            let mut p = Vector3::new(
                (i as f64 + 0.5) * self.spacing,
                (j as f64 + 0.5) * self.spacing,
                (h as f64 + 0.5) * self.spacing + self.z0,
            );
            if self.jitter > 0.0 {
                p.x += rng.random_range(-self.jitter..self.jitter);
                p.y += rng.random_range(-self.jitter..self.jitter);
            }
            let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            let q = UnitQuaternion::from_scaled_axis(axis * 3.0);
            let v = if self.speed > 0.0 {
                Vector3::from_fn(|_, _| rng.random_range(-self.speed..self.speed))
            } else {
                Vector3::zeros()
            };
            w.add_body(0, rho, p, q, v, Vector3::zeros());
        }
    }
}
