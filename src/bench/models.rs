//! `bench models`' measurement: one settled packing of each shape model's study grain (the
//! clump `jgs-tetra`, the potential particle `jgs-tetra-pp`) in the same box, with the same
//! grain count, contact set and time step, timed in alternating rounds of the same steps,
//! with each model's stage times and the potential pass's counters summed over the rounds.

use super::Settle;
use super::kernel_rounds::settled_packing_of;
use crate::dem::potential::{PassCounters, Solver};
use crate::dem::{Unstable, World};
use crate::scene::grain::Model;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Steps run before each timed measurement (not timed, not counted).
pub const WARM_UP_STEPS: u64 = 10;

/// The models in the order of the first round.
pub const MODELS: [Model; 2] = [Model::Clump, Model::Potential];

/// What `bench models` measures.
#[derive(Clone, Debug)]
pub struct Plan {
    pub grains: usize,
    pub rounds: usize,
    pub steps: u64,
    pub threads: usize,
    /// Per model, in [`MODELS`] order.
    pub settle: [Settle; 2],
    /// The potential particles' solvers, each timed on the same packing (at least one).
    pub solvers: Vec<Solver>,
}

/// One model's packing and its figures across the rounds.
pub struct ModelRun {
    pub model: Model,
    /// The potential particles' solver (`None` for clumps).
    pub solver: Option<Solver>,
    pub world: World,
    pub settle: Settle,
    /// Simulated time and steps of the settling.
    pub settled_s: f64,
    pub settled_steps: u64,
    pub contacts_per_grain: f64,
    pub candidates_per_grain: f64,
    /// Grain-steps per second, one per round.
    pub rates: Vec<f64>,
    /// Seconds per stage (`StageTimes::seconds` order), summed over the rounds.
    pub stage_s: Vec<(&'static str, f64)>,
    /// Rebuilds of the contact lists over the timed steps.
    pub rebuilds: u64,
    /// The potential pass's counters over the timed steps (`None` for clumps).
    pub counters: Option<PassCounters>,
}

impl ModelRun {
    fn new(model: Model, world: World, settle: Settle) -> Self {
        let grains = world.bodies().len().max(1) as f64;
        Self {
            model,
            solver: (model == Model::Potential).then(|| world.params().potential_solver),
            settle,
            settled_s: world.time(),
            settled_steps: world.step_count(),
            contacts_per_grain: world.contacts().count() as f64 / grains,
            candidates_per_grain: world.candidate_pair_count() as f64 / grains,
            world,
            rates: Vec::new(),
            stage_s: Vec::new(),
            rebuilds: 0,
            counters: None,
        }
    }

    /// Grain-steps timed over all rounds.
    pub fn grain_steps(&self, steps: u64) -> f64 {
        (self.world.bodies().len() as u64 * steps * self.rates.len() as u64) as f64
    }
}

/// Settles (or restores from `packings`) both packings, then times the rounds: the clumps,
/// then the potential packing once per solver of the plan (a copy of the same packing).
pub fn measure(plan: &Plan, packings: Option<&Path>) -> anyhow::Result<Vec<ModelRun>> {
    anyhow::ensure!(
        !plan.solvers.is_empty(),
        "give at least one potential solver"
    );
    let mut runs = Vec::new();
    for (model, settle) in MODELS.into_iter().zip(plan.settle) {
        let mut world = settled_packing_of(model, plan.grains, settle, packings)?;
        world.set_potential_clock(true);
        if model == Model::Clump {
            runs.push(ModelRun::new(model, world, settle));
            continue;
        }
        for &solver in &plan.solvers {
            let mut copy = world.clone();
            copy.set_potential_solver(solver);
            runs.push(ModelRun::new(model, copy, settle));
        }
    }
    time_rounds(&mut runs, plan)?;
    Ok(runs)
}

/// The rounds: every model once a round, the order reversed each round (ABBA), so that the
/// machine's drift falls on both alike.
fn time_rounds(runs: &mut [ModelRun], plan: &Plan) -> Result<(), Unstable> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .expect("thread pool");
    for round in 0..plan.rounds {
        eprint!("\rtiming: round {} of {}   ", round + 1, plan.rounds);
        let _ = std::io::stderr().flush();
        let order: Vec<usize> = if round % 2 == 0 {
            (0..runs.len()).collect()
        } else {
            (0..runs.len()).rev().collect()
        };
        for k in order {
            pool.install(|| time_one(&mut runs[k], plan.steps))?;
        }
    }
    eprintln!();
    Ok(())
}

/// One measurement: `steps` steps after the warm-up, into the run's figures.
fn time_one(run: &mut ModelRun, steps: u64) -> Result<(), Unstable> {
    let w = &mut run.world;
    w.run(WARM_UP_STEPS)?;
    w.reset_stage_times();
    let rebuilds = w.rebuild_count();
    let t0 = Instant::now();
    w.run(steps)?;
    let wall = t0.elapsed().as_secs_f64();
    run.rates
        .push(w.bodies().len() as f64 * steps as f64 / wall.max(f64::MIN_POSITIVE));
    let seconds = w.stage_times().seconds();
    if run.stage_s.is_empty() {
        run.stage_s = seconds.iter().map(|&(n, _)| (n, 0.0)).collect();
    }
    for (sum, (_, s)) in run.stage_s.iter_mut().zip(seconds) {
        sum.1 += s;
    }
    run.counters = match (run.counters, w.potential_counters()) {
        (Some(sum), Some(c)) => Some(sum + c),
        (None, c) => c,
        (sum, None) => sum,
    };
    // A potential world rebuilds its own lists (counted in its counters) besides the
    // tracking spheres' (the world's count, which also rebuilds the potential lists).
    run.rebuilds += match w.potential_counters() {
        Some(c) => c.rebuilds,
        None => w.rebuild_count() - rebuilds,
    };
    Ok(())
}
