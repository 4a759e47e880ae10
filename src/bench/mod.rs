//! Kernel benchmarks: dense settled packings of the study's grain, timed in sphere-steps per
//! second. Used by `aor-campaign bench kernel` and `cargo bench`.

pub mod checkpoint_cost;
pub mod compare;
pub mod compare_rounds;
pub mod kernel_rounds;
pub mod models;
pub mod models_report;
pub mod packings;

pub use crate::dem::packing_scene::{
    LATTICE_SPACING, Lattice, RHO, box_side, class_counts, class_order, mixed_box_side,
    mixed_packing_box, mixed_packing_params, mixed_templates, packing_box, packing_params,
    potential_packing_box, size_ratio_error, small_per_site_side,
};
use crate::dem::{Unstable, World};
use crate::scene::grain::Model;
use std::time::Instant;

/// How far [`dense_packing`] settles. First with local damping, until the kinetic energy is
/// below `ke_ratio` of its peak (after 0.3 s) or for `max_time_s` of simulated time; then
/// without it, as the timed steps run, until the kinetic energy is below `rest_ratio` of that
/// peak and [`REST_STEPS`] steps have gone by without a rebuild of the lists, or for
/// `rest_max_time_s` more.
///
/// The second phase is what makes the packing static. A packing that is still compacting
/// when the damping goes off starts to flow: 50,000 grains stopped at 1e-4 of the peak had
/// 8,700 grains faster than 1 cm/s 300 steps later and 42,000 after 1,200, with the lists
/// rebuilt every 25 steps (the energy books balanced: it is the packing compacting, 4 J of
/// its 116 J of potential energy going to friction). Timing that against a smaller packing
/// at rest compares two states, not two sizes.
#[derive(Clone, Copy, Debug)]
pub struct Settle {
    pub ke_ratio: f64,
    pub max_time_s: f64,
    pub rest_ratio: f64,
    pub rest_max_time_s: f64,
}

impl Default for Settle {
    fn default() -> Self {
        Self {
            ke_ratio: 1e-4,
            max_time_s: 3.0,
            rest_ratio: 1e-6,
            rest_max_time_s: 2.5,
        }
    }
}

/// Steps without a rebuild of the lists that make a packing at rest.
pub const REST_STEPS: u64 = 2000;

/// Where [`dense_packing`] is in its settling, for progress lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SettlePhase {
    Damped,
    Undamped,
}

/// The empty box of `n` grains of `model`'s study grain.
pub fn box_of(model: Model, n: usize, seed: u64) -> World {
    match model {
        Model::Clump => packing_box(n, seed),
        Model::Potential => potential_packing_box(n, seed),
    }
}

/// The empty box of `n` grains of `model`'s study grain at size ratio `ratio` (two classes in
/// equal mass fractions, `dem::packing_scene`): [`box_of`] at `ratio = 1`; the clump only
/// otherwise.
pub fn box_of_sized(model: Model, n: usize, seed: u64, ratio: f64) -> World {
    if ratio == 1.0 {
        return box_of(model, n, seed);
    }
    assert!(
        model == Model::Clump,
        "size ratios are for the clump packing"
    );
    mixed_packing_box(n, seed, ratio)
}

/// `n` grains dropped from a loose lattice into a square box and settled by `settle`; the
/// packing comes back without local damping, as in a collapse.
pub fn dense_packing(
    n: usize,
    seed: u64,
    settle: Settle,
    progress: impl FnMut(SettlePhase, u64, f64),
) -> Result<World, Unstable> {
    settle_packing(packing_box(n, seed), n, seed, settle, progress)
}

/// [`dense_packing`] at size ratio `ratio`: the two classes of `dem::packing_scene` in its
/// box ([`mixed_packing_box`]); at `ratio = 1` [`dense_packing`] itself.
pub fn dense_packing_sized(
    n: usize,
    seed: u64,
    ratio: f64,
    settle: Settle,
    progress: impl FnMut(SettlePhase, u64, f64),
) -> Result<World, Unstable> {
    settle_packing_sized(
        mixed_packing_box(n, seed, ratio),
        n,
        seed,
        ratio,
        settle,
        progress,
    )
}

/// The loose lattice the dense packing of `n` grains at size ratio `ratio` drops from: sites
/// the study's grain fits, as many a side as fit the box.
fn lattice_for(n: usize, ratio: f64) -> Lattice {
    let l = mixed_box_side(n, ratio);
    let spacing = LATTICE_SPACING;
    Lattice {
        per_side: ((l / spacing).floor() as usize).max(1),
        spacing,
        z0: 0.001,
        jitter: 2e-4,
        speed: 0.0,
    }
}

/// `n` grains at size ratio `ratio` on their lattice in `w`, an empty box of
/// [`box_of_sized`] (the study's lattice of one class at `ratio = 1`).
pub fn fill_packing(w: &mut World, n: usize, seed: u64, ratio: f64) {
    let lattice = lattice_for(n, ratio);
    if ratio == 1.0 {
        lattice.fill(w, n, RHO, seed);
    } else {
        let classes = class_order(n, ratio, seed);
        lattice.fill_mixed(w, &classes, small_per_site_side(ratio), RHO, seed);
    }
}

/// [`dense_packing`] of the grains of `w`, an empty box of [`box_of`].
pub fn settle_packing(
    w: World,
    n: usize,
    seed: u64,
    settle: Settle,
    progress: impl FnMut(SettlePhase, u64, f64),
) -> Result<World, Unstable> {
    settle_packing_sized(w, n, seed, 1.0, settle, progress)
}

/// [`dense_packing_sized`] of the grains of `w`, an empty box of [`box_of_sized`].
pub fn settle_packing_sized(
    mut w: World,
    n: usize,
    seed: u64,
    ratio: f64,
    settle: Settle,
    mut progress: impl FnMut(SettlePhase, u64, f64),
) -> Result<World, Unstable> {
    fill_packing(&mut w, n, seed, ratio);
    let mut peak: f64 = 0.0;
    for (phase, allowance, enough) in [
        (SettlePhase::Damped, settle.max_time_s, settle.ke_ratio),
        (
            SettlePhase::Undamped,
            settle.rest_max_time_s,
            settle.rest_ratio,
        ),
    ] {
        if phase == SettlePhase::Undamped {
            w.set_local_damping(0.0);
            if allowance <= 0.0 {
                break;
            }
        }
        let until = w.time() + allowance;
        // Steps since the lists were last rebuilt, counted in the undamped phase.
        let mut still_steps = 0;
        loop {
            let rebuilds = w.rebuild_count();
            w.run(500)?;
            still_steps = if w.rebuild_count() == rebuilds {
                still_steps + 500
            } else {
                0
            };
            let ke = w.energy().kinetic();
            peak = peak.max(ke);
            let ratio = ke / peak.max(f64::MIN_POSITIVE);
            progress(phase, w.step_count(), ratio);
            // At rest, no sphere moves far enough to rebuild the lists: a grain or two can
            // still creep while the energy is below the ratio.
            let still = phase == SettlePhase::Damped || still_steps >= REST_STEPS;
            if w.time() > 0.3 && ratio < enough && still || w.time() > until {
                break;
            }
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The packing comes back static and undamped. Stopped at the end of the damped phase,
    /// 600 grains flow once the damping is off (54 rebuilds of the lists in 2,000 steps,
    /// grains at 0.2 m/s); after the undamped phase the steps a benchmark times hardly
    /// rebuild (2 in 2,000: a grain on the floor creeping now and then) and no grain is
    /// faster than 1 mm/s. The bounds leave a factor of 5 to 10 of room on both sides.
    #[test]
    fn settled_packing_is_at_rest_without_damping() {
        let damped_only = Settle {
            rest_max_time_s: 0.0,
            ..Settle::default()
        };
        let quiet = |settle: Settle| {
            let mut w = dense_packing(600, 3, settle, |_, _, _| {}).unwrap();
            assert_eq!(w.params().local_damping, 0.0);
            let rebuilds = w.rebuild_count();
            w.run(REST_STEPS).unwrap();
            let b = w.bodies();
            let fastest = b.velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
            (w.rebuild_count() - rebuilds, fastest)
        };
        let (flowing, fast) = quiet(damped_only);
        let (rest, slow) = quiet(Settle::default());
        assert!(
            flowing >= 20 && fast > 0.05,
            "{flowing} rebuilds, {fast} m/s"
        );
        assert!(
            rest <= flowing / 10 && slow < 1e-3,
            "{rest} rebuilds, {slow} m/s"
        );
    }
}
