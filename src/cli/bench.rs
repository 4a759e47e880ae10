//! `aor-campaign bench kernel`: sphere-steps per second on dense settled packings.

use crate::bench::Settle;
use crate::bench::compare::median;
use crate::bench::kernel_rounds::{
    Timed, peak_rss_kib, per_round, same_on_1_and_2_threads, settled_packing, time_rounds,
};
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
    let mut packings = Vec::new();
    for &n in &a.sizes {
        packings.push(Timed::new(
            settled_packing(n, settle, a.packings.as_deref())?,
            a.threads.len(),
        ));
    }
    let rounds = a.repeat.max(1);
    let steps = time_rounds(&mut packings, &a.threads, rounds, a.steps)?;
    eprintln!();
    println!(
        "grains  spheres  contacts/sphere  candidates/sphere  threads  sphere-steps/s (median of {rounds})"
    );
    for (p, &n) in packings.iter().zip(&a.sizes) {
        for (t, &threads) in a.threads.iter().enumerate() {
            println!(
                "{n:>6}  {:>7}  {:>15.2}  {:>17.2}  {threads:>7}  {:>14.3e}   {}",
                p.spheres,
                p.contacts,
                p.candidates,
                median(&p.rates[t]),
                p.split[t]
            );
        }
    }
    let per_size: Vec<String> = (a.sizes.iter().zip(&steps))
        .map(|(n, s)| format!("{s} for {n} grains"))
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
        for (p, &n) in packings.iter().zip(&a.sizes) {
            let same = same_on_1_and_2_threads(&p.world, a.check_threads)?;
            println!(
                "{n} grains, {} steps on 1 and on 2 threads from the same state: {}",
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

/// The two scaling ratios, each the median of its per-round ratios: the last packing
/// against the first on the first thread count (linear cost), and every other thread count
/// against the first on the last packing (parallel gain).
fn print_ratios(a: &KernelArgs, packings: &[Timed]) {
    let show = |what: String, r: Vec<f64>| {
        let rounds: Vec<String> = r.iter().map(|v| format!("{v:.2}")).collect();
        println!("{what}: {:.2} (rounds {})", median(&r), rounds.join(", "));
    };
    if let (Some(first), Some(last)) = (packings.first(), packings.last())
        && packings.len() > 1
    {
        show(
            format!(
                "{} against {} grains, {} thread(s)",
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
                    "{} against {} thread(s), {} grains",
                    a.threads[t],
                    a.threads[0],
                    a.sizes[a.sizes.len() - 1]
                ),
                per_round(&last.rates[t], &last.rates[0]),
            );
        }
    }
}
