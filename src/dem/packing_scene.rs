//! The dense packing's scene: grains of the study's shape dropped from a loose simple-cubic
//! lattice into an open square box, with the study's contact set. The kernel's own tests,
//! the verification cases and the benchmarks build their scenes from it; the benchmark of
//! the shape models fills the same box with the study's potential particle.
//!
//! A polydisperse packing (`bench kernel --size-ratio R`) has two classes in equal mass
//! fractions: the study's grain (template 0) and the same grain scaled by `1/R` (template
//! 1), `R^3` small grains for each large one. Its box holds the same solid volume per unit
//! area as the study's, so that it settles about as deep; its lattice's sites are the
//! study's, each holding one large grain or a block of `floor(R)^3` small ones; its time
//! step is `0.3 t_ref` of the small grain. At `R = 1` it is the study's packing itself.

use super::potential::PotentialGrain;
use super::walls::open_box;
use super::{ClumpTemplate, ContactModel, Params, World};
use nalgebra::{UnitQuaternion, Vector3};
use rand::seq::SliceRandom;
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
            let p = Vector3::new(
                (i as f64 + 0.5) * self.spacing,
                (j as f64 + 0.5) * self.spacing,
                (h as f64 + 0.5) * self.spacing + self.z0,
            );
            self.add_drawn(w, &mut rng, 0, rho, p, self.jitter);
        }
    }

    /// Adds one body per entry of `classes`, of that template (0: large, 1: small), in that
    /// order: a large grain takes a site of its own, small grains fill a block of
    /// `per_site^3` sub-sites (`spacing / per_site` apart, jittered by `jitter / per_site`)
    /// of the next free site before the next block is opened. Draws per grain as
    /// [`Self::fill`] does: jitter, then orientation, then velocity.
    pub fn fill_mixed(
        &self,
        w: &mut World,
        classes: &[usize],
        per_site: usize,
        rho: f64,
        seed: u64,
    ) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let s = self.per_side;
        let k = per_site.max(1);
        let mut next_site = 0;
        // The open block of small grains: its site and how many of its sub-sites are taken.
        let mut block: Option<(usize, usize)> = None;
        for &class in classes {
            let (site, sub) = if class == 0 {
                next_site += 1;
                (next_site - 1, None)
            } else {
                let (site, taken) = match block {
                    Some((site, taken)) if taken < k * k * k => (site, taken),
                    _ => {
                        next_site += 1;
                        (next_site - 1, 0)
                    }
                };
                block = Some((site, taken + 1));
                (site, Some(taken))
            };
            let (i, j, h) = (site % s, (site / s) % s, site / (s * s));
            let corner = Vector3::new(
                i as f64 * self.spacing,
                j as f64 * self.spacing,
                h as f64 * self.spacing + self.z0,
            );
            let (p, jitter) = match sub {
                None => (corner + Vector3::repeat(0.5 * self.spacing), self.jitter),
                Some(m) => {
                    let step = self.spacing / k as f64;
                    let (a, b, c) = (m % k, (m / k) % k, m / (k * k));
                    let offset = Vector3::new(a as f64 + 0.5, b as f64 + 0.5, c as f64 + 0.5);
                    (corner + offset * step, self.jitter / k as f64)
                }
            };
            self.add_drawn(w, &mut rng, class, rho, p, jitter);
        }
    }

    /// Adds a body of `template` at `p`, drawing from `rng` its horizontal jitter (within
    /// `±jitter`), then its orientation, then its velocity (within `±speed`).
    fn add_drawn(
        &self,
        w: &mut World,
        rng: &mut rand_chacha::ChaCha8Rng,
        template: usize,
        rho: f64,
        mut p: Vector3<f64>,
        jitter: f64,
    ) {
        if jitter > 0.0 {
            p.x += rng.random_range(-jitter..jitter);
            p.y += rng.random_range(-jitter..jitter);
        }
        let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let q = UnitQuaternion::from_scaled_axis(axis * 3.0);
        let v = if self.speed > 0.0 {
            Vector3::from_fn(|_, _| rng.random_range(-self.speed..self.speed))
        } else {
            Vector3::zeros()
        };
        w.add_body(template, rho, p, q, v, Vector3::zeros());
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

/// Why a size ratio is refused (`None`: it is a finite number of at least 1).
pub fn size_ratio_error(ratio: f64) -> Option<String> {
    (!(ratio.is_finite() && ratio >= 1.0)).then(|| {
        format!(
            "--size-ratio: {ratio} is not a size ratio (the largest over the smallest diameter: a finite number of at least 1)"
        )
    })
}

/// The two classes' templates at size ratio `ratio`: the study's grain, and it scaled by
/// `1 / ratio`.
pub fn mixed_templates(ratio: f64) -> Vec<ClumpTemplate> {
    let large = ClumpTemplate::jgs_tetra();
    let small = large.scaled(&format!("{} x{}", large.name, 1.0 / ratio), 1.0 / ratio);
    vec![large, small]
}

/// The grains of each class, `[large, small]`, of `n` grains in equal mass fractions at size
/// ratio `ratio`: number fractions `1 / (1 + R^3)` and `R^3 / (1 + R^3)`, rounded by largest
/// remainder (a tie to the large class).
pub fn class_counts(n: usize, ratio: f64) -> [usize; 2] {
    let r3 = ratio.powi(3);
    let c = super::quota::largest_remainder(n, &[1.0 / (1.0 + r3), r3 / (1.0 + r3)]);
    [c[0], c[1]]
}

/// Each grain's class (0: large, 1: small) in fill order: [`class_counts`] of each, shuffled
/// by a ChaCha8 generator from `seed` (its stream 1; the lattice draws from stream 0).
pub fn class_order(n: usize, ratio: f64, seed: u64) -> Vec<usize> {
    let [large, small] = class_counts(n, ratio);
    let mut classes: Vec<usize> = std::iter::repeat_n(0, large)
        .chain(std::iter::repeat_n(1, small))
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    classes.shuffle(&mut rng);
    classes
}

/// The number of study grains of the same solid volume as `n` grains at size ratio `ratio`.
pub fn equivalent_grains(n: usize, ratio: f64) -> f64 {
    let [large, small] = class_counts(n, ratio);
    large as f64 + small as f64 / ratio.powi(3)
}

/// The dense packing's lattice spacing: the study's grain, 5 mm in radius, fits a site.
pub const LATTICE_SPACING: f64 = 2.05 * 5e-3;

/// Side of the square box of `n` grains at size ratio `ratio`: [`box_side`] of the same
/// solid volume, so that it settles about as deep, and at least one lattice site wide.
pub fn mixed_box_side(n: usize, ratio: f64) -> f64 {
    if ratio == 1.0 {
        box_side(n)
    } else {
        (0.1 * (equivalent_grains(n, ratio) / 2150.0).sqrt()).max(LATTICE_SPACING)
    }
}

/// [`packing_params`] with the time step `0.3 t_ref` of the small grain at size ratio
/// `ratio` (the contacts' stiffness is the same, the small grain `R^3` lighter).
pub fn mixed_packing_params(seed: u64, ratio: f64) -> Params {
    let mut p = packing_params(seed);
    if ratio != 1.0 {
        let small = ClumpTemplate::jgs_tetra().volume / ratio.powi(3);
        p.dt = 0.3 * (RHO * small / p.contact.kn).sqrt();
    }
    p
}

/// The empty box that the dense packing at size ratio `ratio` fills with `n` grains: at
/// `ratio = 1` [`packing_box`] itself; else with the two classes' templates
/// ([`mixed_templates`]).
pub fn mixed_packing_box(n: usize, seed: u64, ratio: f64) -> World {
    if ratio == 1.0 {
        return packing_box(n, seed);
    }
    let mut w = World::new(mixed_packing_params(seed, ratio), mixed_templates(ratio));
    for wall in open_box(mixed_box_side(n, ratio)) {
        w.add_wall(wall);
    }
    w
}

/// Small grains along a lattice site's side at size ratio `ratio`, `floor(R)`: a site holds
/// the cube of them.
pub fn small_per_site_side(ratio: f64) -> usize {
    (ratio.floor() as usize).max(1)
}
