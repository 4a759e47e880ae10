//! `aor-campaign bench kernel`: sphere-steps per second on dense settled packings.

use crate::bench::Settle;
use crate::bench::compare::median;
use crate::bench::kernel_rounds::{
    Timed, peak_rss_kib, per_round, same_on_1_and_2_threads, settled_packing,
    settled_packing_sized, time_rounds,
};
use crate::scene::grain::Model;
use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum BenchCommand {
    /// Dense settled packings of the study's grain, 1 and 2 threads.
    Kernel(KernelArgs),
    /// Ours against LAMMPS (dense packing) and YADE (plane-strain run), alternately, 1 thread.
    Compare(super::bench_compare::CompareArgs),
    /// The clump and the potential particle of the study's grain on the same settled scene,
    /// alternately: grain-steps per second, their ratio, the potential step's stages.
    Models(super::bench_models::ModelsArgs),
    /// What a run's checkpoint costs: its size and write time on packings of the study's
    /// grain, and the overhead at a checkpoint interval.
    Checkpoint(CheckpointArgs),
}

#[derive(clap::Args)]
pub struct CheckpointArgs {
    /// Packing sizes (grains).
    #[arg(long, value_delimiter = ',', default_value = "2000,20000,50000")]
    sizes: Vec<usize>,
    /// Checkpoints written (and timed) per packing.
    #[arg(long, default_value_t = 5)]
    rounds: usize,
    /// Simulated time of damped settling from the lattice, s (a shorter one leaves fewer
    /// contacts; a packing from --packings is used as it was saved).
    #[arg(long, default_value_t = 0.3)]
    settle_time: f64,
    /// The interval the overhead is given for, s.
    #[arg(long, default_value_t = crate::run::checkpoint::DEFAULT_INTERVAL_S)]
    interval: f64,
    /// Where the checkpoints are written (the file system matters: the write is synced).
    #[arg(long, default_value = ".aor-bench-checkpoints")]
    dir: std::path::PathBuf,
    /// Settled packings saved by `bench kernel --packings DIR` (same settling): used when
    /// there, saved there otherwise.
    #[arg(long)]
    packings: Option<std::path::PathBuf>,
    /// Also the reference scene of the LAMMPS comparison (2,150 grains settled to rest: the
    /// contacts of a packing at rest; a few minutes to settle).
    #[arg(long)]
    reference: bool,
}

#[derive(clap::Args)]
pub struct KernelArgs {
    /// Packing sizes (grains).
    #[arg(long, value_delimiter = ',', default_value = "2000,20000")]
    sizes: Vec<usize>,
    /// Size ratios, the largest over the smallest grain diameter (finite, at least 1): two
    /// classes in equal mass fractions, the study's grain and it scaled by 1/R (R^3 small
    /// grains to a large one, --sizes grains in all, in a box of the same solid volume per
    /// unit area, at 0.3 t_ref of the small grain); 1 is the study's packing of one size.
    /// Each size is packed at each ratio; the ratios are timed in turn within each round.
    #[arg(long, value_delimiter = ',', default_value = "1", value_parser = parse_size_ratio)]
    size_ratio: Vec<f64>,
    /// Thread counts.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Timed steps per measurement of the largest packing; smaller ones run as many more
    /// steps as make the same sphere-steps.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Rounds: each times every packing on every thread count in turn; the medians are
    /// printed, and the ratios between sizes and between thread counts per round.
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Settle each packing with local damping until its kinetic energy is below this
    /// fraction of its peak...
    #[arg(long, default_value_t = 1e-4)]
    settle_ratio: f64,
    /// ...or for at most this much simulated time, s (with local damping)...
    #[arg(long, default_value_t = 3.0)]
    settle_max_time: f64,
    /// ...then without local damping, as timed, until the kinetic energy is below this
    /// fraction of its peak and 2,000 steps have gone by without a rebuild of the lists (the
    /// packing at rest)...
    #[arg(long, default_value_t = 1e-6)]
    rest_ratio: f64,
    /// ...or for at most this much more simulated time, s (0: skip; a packing still
    /// compacting then flows once the damping is off).
    #[arg(long, default_value_t = 2.5)]
    rest_max_time: f64,
    /// After timing, run this many steps from the same state on 1 and on 2 threads and
    /// compare every body's position and velocity bit for bit (0: skip).
    #[arg(long, default_value_t = 0)]
    check_threads: u64,
    /// Keep the settled packings in this folder: one saved there by an earlier run with the
    /// same size and settling is restored instead of settled again (the same state, bit for
    /// bit), and a packing settled now is saved there.
    #[arg(long)]
    packings: Option<std::path::PathBuf>,
}

/// A `--size-ratio` value: a finite number of at least 1.
fn parse_size_ratio(s: &str) -> Result<f64, String> {
    let rule =
        "a size ratio is the largest over the smallest diameter, a finite number of at least 1";
    match s.trim().parse::<f64>() {
        Ok(r) if crate::bench::size_ratio_error(r).is_none() => Ok(r),
        _ => Err(format!("{s} is not a size ratio ({rule})")),
    }
}

pub fn run(cmd: &BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Kernel(a) => kernel(a),
        BenchCommand::Compare(a) => super::bench_compare::run(a),
        BenchCommand::Models(a) => super::bench_models::run(a),
        BenchCommand::Checkpoint(a) => checkpoint(a),
    }
}

fn checkpoint(a: &CheckpointArgs) -> anyhow::Result<ExitCode> {
    use crate::bench::checkpoint_cost::measure;
    let settle = Settle {
        max_time_s: a.settle_time,
        rest_max_time_s: 0.0,
        ..Settle::default()
    };
    std::fs::create_dir_all(&a.dir)?;
    println!(
        "| grains | spheres | contacts per sphere | checkpoint, MB | write, s (median [min, max] of {}) | write / step | overhead at {} s |",
        a.rounds, a.interval
    );
    println!("|---:|---:|---:|---:|---|---:|---:|");
    let mut worlds: Vec<Box<dyn FnOnce() -> anyhow::Result<crate::dem::World>>> = Vec::new();
    if a.reference {
        worlds.push(Box::new(|| {
            eprintln!("settling the LAMMPS reference packing (2,150 grains) to rest");
            Ok(crate::bench::compare::lammps_packing(1)?)
        }));
    }
    for &n in &a.sizes {
        let packings = a.packings.clone();
        worlds.push(Box::new(move || {
            settled_packing(n, settle, packings.as_deref())
        }));
    }
    for world in worlds {
        let mut w = world()?;
        let c = measure(&mut w, a.rounds, 20, &a.dir)?;
        let mut sorted = c.write_s.clone();
        sorted.sort_by(f64::total_cmp);
        let med = median(&c.write_s);
        println!(
            "| {} | {} | {:.2} | {:.1} | {:.3} [{:.3}, {:.3}] | {:.0} steps | {:.3} % |",
            c.grains,
            c.spheres,
            c.contacts as f64 / c.spheres as f64,
            c.bytes as f64 / 1e6,
            med,
            sorted[0],
            sorted[sorted.len() - 1],
            med / c.step_s,
            100.0 * med / a.interval
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn kernel(a: &KernelArgs) -> anyhow::Result<ExitCode> {
    let settle = crate::bench::Settle {
        ke_ratio: a.settle_ratio,
        max_time_s: a.settle_max_time,
        rest_ratio: a.rest_ratio,
        rest_max_time_s: a.rest_max_time,
    };
    // Every size at every ratio, size-major: a round times the ratios of a size in turn.
    let mut packings = Vec::new();
    let mut labels = Vec::new();
    for &n in &a.sizes {
        for &ratio in &a.size_ratio {
            let world =
                settled_packing_sized(Model::Clump, n, ratio, settle, a.packings.as_deref())?;
            packings.push(Timed::new(world, a.threads.len()));
            labels.push((n, ratio));
        }
    }
    let rounds = a.repeat.max(1);
    let steps = time_rounds(&mut packings, &a.threads, rounds, a.steps)?;
    eprintln!();
    print_table(a, &packings, &labels, rounds);
    let per_size: Vec<String> = (labels.iter().zip(&steps))
        .map(|((n, ratio), s)| {
            if a.size_ratio.len() > 1 {
                format!("{s} for {n} grains at ratio {ratio}")
            } else {
                format!("{s} for {n} grains")
            }
        })
        .collect();
    println!("timed steps per measurement: {}", per_size.join(", "));
    print_ratios(a, &packings);
    if let (Some(kib), Some(p)) = (peak_rss_kib(), packings.last()) {
        // The process's peak: the last packing's when sizes grow (the smaller ones are
        // still held, a few per cent of it).
        let w = &p.world;
        println!(
            "peak RSS {:.1} MiB: {:.0} bytes per sphere of the last packing ({} spheres, {} candidate pairs, {} contacts)",
            kib as f64 / 1024.0,
            kib as f64 * 1024.0 / p.spheres as f64,
            p.spheres,
            w.candidate_pair_count(),
            w.contacts().count()
        );
    }
    if a.check_threads > 0 {
        for (p, &(n, ratio)) in packings.iter().zip(&labels) {
            let same = same_on_1_and_2_threads(&p.world, a.check_threads)?;
            let at = if ratio == 1.0 {
                String::new()
            } else {
                format!(" at size ratio {ratio}")
            };
            println!(
                "{n} grains{at}, {} steps on 1 and on 2 threads from the same state: {}",
                a.check_threads,
                if same {
                    "identical positions and velocities"
                } else {
                    "DIFFERENT"
                }
            );
            if !same {
                return Ok(ExitCode::FAILURE);
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Median and range, `m [lo, hi]`, with `fmt` for each.
fn median_range(v: &[f64], fmt: impl Fn(f64) -> String) -> String {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{} [{}, {}]", fmt(median(v)), fmt(lo), fmt(hi))
}

/// Per packing and thread count: its time step; what explains the rate (spheres per occupied cell,
/// candidates and contacts per sphere, list rebuilds per 1,000 timed steps), the rate's
/// median and range over the rounds, the rate over the same size's at size ratio 1 (or the
/// first ratio given), the median and range of per-round ratios, and the last round's
/// stage split.
fn print_table(a: &KernelArgs, packings: &[Timed], labels: &[(usize, f64)], rounds: usize) {
    let base_ratio = if a.size_ratio.contains(&1.0) {
        1.0
    } else {
        a.size_ratio[0]
    };
    println!(
        "grains  size ratio  dt, us  spheres  spheres/cell  candidates/sphere  contacts/sphere  rebuilds/1000 steps  threads  sphere-steps/s, median [min, max] of {rounds}  vs ratio {base_ratio}, median [min, max]"
    );
    for (p, &(n, ratio)) in packings.iter().zip(labels) {
        let base = (packings.iter().zip(labels)).find(|(_, l)| **l == (n, base_ratio));
        for (t, &threads) in a.threads.iter().enumerate() {
            let against = match base {
                Some((b, _)) => {
                    median_range(&per_round(&p.rates[t], &b.rates[t]), |v| format!("{v:.2}"))
                }
                None => "-".into(),
            };
            println!(
                "{n:>6}  {ratio:>10}  {:>6.2}  {:>7}  {:>12.2}  {:>17.2}  {:>15.2}  {:>19.2}  {threads:>7}  {:>38}  {against:>24}   {}",
                1e6 * p.world.params().dt,
                p.spheres,
                p.cells.spheres_per_occupied_cell(),
                p.candidates,
                p.contacts,
                p.rebuilds_per_1000_steps(),
                median_range(&p.rates[t], |v| format!("{v:.3e}")),
                p.split[t]
            );
        }
    }
}

/// The two scaling ratios, each the median of its per-round ratios: the last packing
/// against the first on the first thread count (linear cost), and every other thread count
/// against the first on the last packing (parallel gain).
fn print_ratios(a: &KernelArgs, packings: &[Timed]) {
    let show = |what: String, r: Vec<f64>| {
        let rounds: Vec<String> = r.iter().map(|v| format!("{v:.2}")).collect();
        println!("{what}: {:.2} (rounds {})", median(&r), rounds.join(", "));
    };
    // At the first size ratio: every `size_ratio.len()`-th packing.
    let packings: Vec<&Timed> = packings.iter().step_by(a.size_ratio.len()).collect();
    let at = if a.size_ratio.len() > 1 {
        format!(", size ratio {}", a.size_ratio[0])
    } else {
        String::new()
    };
    if let (Some(first), Some(last)) = (packings.first(), packings.last())
        && packings.len() > 1
    {
        show(
            format!(
                "{} against {} grains, {} thread(s){at}",
                a.sizes[a.sizes.len() - 1],
                a.sizes[0],
                a.threads[0]
            ),
            per_round(&last.rates[0], &first.rates[0]),
        );
    }
    if let Some(last) = packings.last() {
        for t in 1..a.threads.len() {
            show(
                format!(
                    "{} against {} thread(s), {} grains{at}",
                    a.threads[t],
                    a.threads[0],
                    a.sizes[a.sizes.len() - 1]
                ),
                per_round(&last.rates[t], &last.rates[0]),
            );
        }
    }
}
