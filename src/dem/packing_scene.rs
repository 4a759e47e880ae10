//! The dense packing's scene: grains of the study's shape dropped from a loose simple-cubic
//! lattice into an open square box, with the study's contact set. The kernel's own tests,
//! the verification cases and the benchmarks build their scenes from it; the benchmark of
//! the shape models fills the same box with the study's potential particle.

use super::potential::PotentialGrain;
use super::walls::open_box;
use super::{ClumpTemplate, ContactModel, Params, World};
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

pub const RHO: f64 = 10_000.0;

/// Side of the square box that holds `n` grains about 10 cm deep once settled (the study's
/// plane-strain sample: 2,150 grains in 0.1 x 0.1 m).
pub fn box_side(n: usize) -> f64 {
    0.1 * (n as f64 / 2150.0).sqrt()
}

/// The study's contact set at `dt = 0.3 t_ref`, with local damping for the settling.
pub fn packing_params(seed: u64) -> Params {
    let t = ClumpTemplate::jgs_tetra();
    let contact = ContactModel::study_default();
    let t_ref = (RHO * t.volume / contact.kn).sqrt();
    Params {
        dt: 0.3 * t_ref,
        seed,
        contact,
        local_damping: 0.4,
        ..Params::default()
    }
}

/// The empty box that the benchmarks' dense packing fills with `n` grains.
pub fn packing_box(n: usize, seed: u64) -> World {
    let mut w = World::new(packing_params(seed), vec![ClumpTemplate::jgs_tetra()]);
    for wall in open_box(box_side(n)) {
        w.add_wall(wall);
    }
    w
}

/// The same box for `jgs-tetra-pp`, the potential particle of the study's grain, with the
/// same contact set and time step (the clump's: the particle is a little heavier, so the
/// step is a little further below its own `0.3 t_ref`).
pub fn potential_packing_box(n: usize, seed: u64) -> World {
    let mut w = World::potential(packing_params(seed), vec![PotentialGrain::jgs_tetra_pp()]);
    for wall in open_box(box_side(n)) {
        w.add_wall(wall);
    }
    w
}
