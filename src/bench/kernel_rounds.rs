//! `bench kernel`'s measurement: the settled packings (restored from disk or settled and
//! saved), timed in rounds over every packing and thread count in turn, each measurement
//! the same sphere-steps, with the stage split, what explains a rate (spheres per cell,
//! candidates and contacts per sphere, list rebuilds) and the checks the command prints.

use super::{Settle, SettlePhase, box_of_sized, packings, settle_packing_sized, time_steps};
use crate::dem::neighbors::CellCounts;
use crate::dem::{Unstable, World};
use crate::scene::grain::Model;
use std::io::Write;

/// One packing's figures across the rounds.
pub struct Timed {
    pub world: World,
    pub spheres: usize,
    /// Contacts (with the walls too) and candidate pairs per sphere, before the first round.
    pub contacts: f64,
    pub candidates: f64,
    /// The broad phase's cell grid before the first round.
    pub cells: CellCounts,
    /// Per thread count (in `--threads` order): the rate of each round, and the stage split
    /// of the last round.
    pub rates: Vec<Vec<f64>>,
    pub split: Vec<String>,
    /// Steps run and list rebuilds over every measurement.
    pub steps_run: u64,
    pub rebuilds: u64,
}

impl Timed {
    /// A packing before its first round, for `threads` thread counts.
    pub fn new(mut world: World, threads: usize) -> Self {
        let spheres = world.spheres().len();
        Self {
            contacts: world.contacts().count() as f64 / spheres as f64,
            candidates: world.candidate_pair_count() as f64 / spheres as f64,
            cells: world.cell_counts(),
            spheres,
            world,
            rates: vec![Vec::new(); threads],
            split: vec![String::new(); threads],
            steps_run: 0,
            rebuilds: 0,
        }
    }

    /// List rebuilds per 1,000 steps over every measurement.
    pub fn rebuilds_per_1000_steps(&self) -> f64 {
        1000.0 * self.rebuilds as f64 / self.steps_run.max(1) as f64
    }
}

/// Rounds over every packing and thread count in turn, so that a ratio between two of them
/// is measured side by side: this machine's speed drifts by 10-20 % over minutes. Every
/// measurement does the same sphere-steps (`steps` of the largest packing), so that each
/// one spans about the same wall time. Returns the steps of each packing's measurement.
pub fn time_rounds(
    packings: &mut [Timed],
    threads: &[usize],
    rounds: usize,
    steps: u64,
) -> Result<Vec<u64>, Unstable> {
    let most = packings.iter().map(|p| p.spheres).max().unwrap_or(1);
    let steps: Vec<u64> = packings
        .iter()
        .map(|p| (steps * most as u64).div_ceil(p.spheres.max(1) as u64))
        .collect();
    for round in 0..rounds {
        eprint!("\rtiming: round {} of {rounds}   ", round + 1);
        let _ = std::io::stderr().flush();
        for (p, &steps) in packings.iter_mut().zip(&steps) {
            for (t, &threads) in threads.iter().enumerate() {
                p.world.reset_stage_times();
                let (rebuilds, step) = (p.world.rebuild_count(), p.world.step_count());
                p.rates[t].push(time_steps(&mut p.world, steps, threads)?);
                let rebuilt = p.world.rebuild_count() - rebuilds;
                p.split[t] = stage_split(&p.world, rebuilt);
                p.rebuilds += rebuilt;
                p.steps_run += p.world.step_count() - step;
            }
        }
    }
    eprintln!();
    Ok(steps)
}

/// Per-round ratios `x[i] / y[i]`.
pub fn per_round(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).map(|(x, y)| x / y).collect()
}

/// The packing of `n` grains: restored from `dir` where it was saved, else settled (and then
/// saved there).
pub fn settled_packing(
    n: usize,
    settle: Settle,
    dir: Option<&std::path::Path>,
) -> anyhow::Result<World> {
    settled_packing_of(Model::Clump, n, settle, dir)
}

/// [`settled_packing`] of `model`'s study grain.
pub fn settled_packing_of(
    model: Model,
    n: usize,
    settle: Settle,
    dir: Option<&std::path::Path>,
) -> anyhow::Result<World> {
    settled_packing_sized(model, n, 1.0, settle, dir)
}

/// [`settled_packing_of`] at size ratio `ratio` (`super::dense_packing_sized`; 1: one size).
pub fn settled_packing_sized(
    model: Model,
    n: usize,
    ratio: f64,
    settle: Settle,
    dir: Option<&std::path::Path>,
) -> anyhow::Result<World> {
    const SEED: u64 = 1;
    if let Some(why) = super::size_ratio_error(ratio) {
        anyhow::bail!(why);
    }
    let mut grains = match model {
        Model::Clump => format!("{n} grains"),
        other => format!("{n} {} grains", other.name()),
    };
    if ratio != 1.0 {
        grains = format!("{grains} at size ratio {ratio}");
    }
    if let Some(dir) = dir {
        match packings::load(dir, model, n, SEED, ratio, &settle) {
            Ok(Some(w)) => {
                eprintln!(
                    "{grains} restored from {} (settled to t = {:.3} s, {} steps)",
                    packings::path_for(dir, model, n, SEED, ratio, &settle).display(),
                    w.time(),
                    w.step_count()
                );
                return Ok(w);
            }
            Ok(None) => {}
            // Settled again and saved over it.
            Err(why) => eprintln!("ignoring {why}"),
        }
    }
    let mut last_ratio = f64::NAN;
    let empty = box_of_sized(model, n, SEED, ratio);
    let w = settle_packing_sized(empty, n, SEED, ratio, settle, |phase, step, ke| {
        last_ratio = ke;
        let phase = match phase {
            SettlePhase::Damped => "damped",
            SettlePhase::Undamped => "undamped",
        };
        eprint!("\rsettling {grains} ({phase}): step {step}, KE/peak {ke:.1e}   ");
        let _ = std::io::stderr().flush();
    })?;
    eprintln!();
    eprintln!(
        "{grains} settled at t = {:.3} s ({} steps), KE/peak {last_ratio:.1e}",
        w.time(),
        w.step_count()
    );
    if let Some(dir) = dir {
        let path = packings::store(dir, model, n, SEED, ratio, &settle, &w)?;
        eprintln!("saved to {}", path.display());
    }
    Ok(w)
}

/// The stage shares of the last measurement, and how often it rebuilt the lists (none in a
/// packing at rest).
pub fn stage_split(w: &World, rebuilds: u64) -> String {
    // A clump world has no potential pass.
    let clumps = w.potential_counters().is_none();
    let split: Vec<String> = w
        .stage_times()
        .shares()
        .iter()
        .filter(|(n, _)| !(clumps && *n == "potential"))
        .map(|(n, s)| format!("{n} {:.0}%", 100.0 * s))
        .chain(std::iter::once(format!("{rebuilds} rebuilds")))
        .collect();
    split.join(", ")
}

/// The process's peak resident set (`VmHWM` of /proc/self/status), KiB; `None` elsewhere.
pub fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

pub fn same_on_1_and_2_threads(w: &World, steps: u64) -> anyhow::Result<bool> {
    let run = |threads: usize| -> anyhow::Result<crate::dem::Bodies> {
        let mut copy = w.clone();
        // Every loop split: the 2,150-grain packing's would not in sized pieces.
        crate::dem::split::finest_on(threads, || copy.run(steps))??;
        Ok(copy.bodies().clone())
    };
    let (one, two) = (run(1)?, run(2)?);
    Ok(one.position == two.position && one.velocity == two.velocity)
}
