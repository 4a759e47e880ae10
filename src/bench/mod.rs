//! Kernel benchmarks: dense settled packings of the study's grain, timed in sphere-steps per
//! second. Used by `aor-campaign bench kernel` and `cargo bench`.

pub mod compare;
pub mod lattice;

use crate::dem::{ClumpTemplate, ContactModel, Params, Unstable, World, walls::open_box};
use lattice::Lattice;
use std::time::Instant;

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

/// How far [`dense_packing`] settles: until the kinetic energy is below `ke_ratio` of its
/// peak (after 0.3 s), or `max_time_s` of simulated time.
#[derive(Clone, Copy, Debug)]
pub struct Settle {
    pub ke_ratio: f64,
    pub max_time_s: f64,
}

impl Default for Settle {
    fn default() -> Self {
        Self {
            ke_ratio: 1e-7,
            max_time_s: 3.0,
        }
    }
}

/// `n` grains dropped from a loose lattice into a square box and settled by `settle`;
/// local damping is switched off at the end, as in a collapse.
pub fn dense_packing(
    n: usize,
    seed: u64,
    settle: Settle,
    mut progress: impl FnMut(u64, f64),
) -> Result<World, Unstable> {
    let mut w = World::new(packing_params(seed), vec![ClumpTemplate::jgs_tetra()]);
    let l = box_side(n);
    for wall in open_box(l) {
        w.add_wall(wall);
    }
    let spacing = 2.05 * 5e-3;
    Lattice {
        per_side: ((l / spacing).floor() as usize).max(1),
        spacing,
        z0: 0.001,
        jitter: 2e-4,
        speed: 0.0,
    }
    .fill(&mut w, n, RHO, seed);
    let mut peak: f64 = 0.0;
    loop {
        w.run(500)?;
        let ke = w.energy().kinetic();
        peak = peak.max(ke);
        progress(w.step_count(), ke / peak.max(f64::MIN_POSITIVE));
        if w.time() > 0.3 && ke < settle.ke_ratio * peak || w.time() > settle.max_time_s {
            break;
        }
    }
    w.params.local_damping = 0.0;
    Ok(w)
}

/// Sphere-steps per second over `steps` steps on `threads` threads.
pub fn time_steps(w: &mut World, steps: u64, threads: usize) -> Result<f64, Unstable> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let spheres = w.spheres().len() as f64;
    pool.install(|| {
        w.run(10)?;
        let t0 = Instant::now();
        w.run(steps)?;
        Ok(spheres * steps as f64 / t0.elapsed().as_secs_f64())
    })
}
