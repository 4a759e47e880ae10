//! `aor-campaign bench kernel`: sphere-steps per second on dense settled packings.

use crate::bench::{dense_packing, time_steps};
use std::io::Write;
use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum BenchCommand {
    /// Dense settled packings of the study's grain, 1 and 2 threads.
    Kernel(KernelArgs),
    /// Ours against LAMMPS (dense packing) and YADE (plane-strain run), alternately, 1 thread.
    Compare(super::bench_compare::CompareArgs),
}

#[derive(clap::Args)]
pub struct KernelArgs {
    /// Packing sizes (grains).
    #[arg(long, value_delimiter = ',', default_value = "2000,20000")]
    sizes: Vec<usize>,
    /// Thread counts.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Timed steps per measurement.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Repetitions (the median is printed).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Settle each packing until its kinetic energy is below this fraction of its peak...
    #[arg(long, default_value_t = 1e-7)]
    settle_ratio: f64,
    /// ...or for at most this much simulated time, s.
    #[arg(long, default_value_t = 3.0)]
    settle_max_time: f64,
    /// After timing, run this many steps from the same state on 1 and on 2 threads and
    /// compare every body's position and velocity bit for bit (0: skip).
    #[arg(long, default_value_t = 0)]
    check_threads: u64,
}

pub fn run(cmd: &BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Kernel(a) => kernel(a),
        BenchCommand::Compare(a) => super::bench_compare::run(a),
    }
}

fn kernel(a: &KernelArgs) -> anyhow::Result<ExitCode> {
    println!(
        "grains  spheres  contacts/sphere  candidates/sphere  threads  sphere-steps/s (median of {})",
        a.repeat
    );
    for &n in &a.sizes {
        let settle = crate::bench::Settle {
            ke_ratio: a.settle_ratio,
            max_time_s: a.settle_max_time,
        };
        let mut w = dense_packing(n, 1, settle, |step, ratio| {
            eprint!("\rsettling {n} grains: step {step}, KE/peak {ratio:.1e}   ");
            let _ = std::io::stderr().flush();
        })?;
        eprintln!();
        let spheres = w.spheres().len();
        let contacts = w.contacts().count() as f64 / spheres as f64;
        let candidates = w.candidate_pair_count() as f64 / spheres as f64;
        for &t in &a.threads {
            let mut rates = Vec::new();
            for _ in 1..a.repeat.max(1) {
                rates.push(time_steps(&mut w, a.steps, t)?);
            }
            w.reset_stage_times();
            rates.push(time_steps(&mut w, a.steps, t)?);
            rates.sort_by(f64::total_cmp);
            let split: Vec<String> = w
                .stage_times()
                .shares()
                .iter()
                .map(|(n, s)| format!("{n} {:.0}%", 100.0 * s))
                .chain(std::iter::once(format!("{} rebuilds", w.rebuild_count())))
                .collect();
            println!(
                "{n:>6}  {spheres:>7}  {contacts:>15.2}  {candidates:>17.2}  {t:>7}  {:>14.3e}   {}",
                rates[rates.len() / 2],
                split.join(", ")
            );
        }
        if let Some(kib) = peak_rss_kib() {
            // The process's peak so far: the largest packing's, when sizes grow.
            println!(
                "peak RSS {:.1} MiB: {:.0} bytes per sphere ({} spheres, {} candidate pairs, {} contacts)",
                kib as f64 / 1024.0,
                kib as f64 * 1024.0 / spheres as f64,
                spheres,
                w.candidate_pair_count(),
                w.contacts().count()
            );
        }
        if a.check_threads > 0 {
            let same = same_on_1_and_2_threads(&w, a.check_threads)?;
            println!(
                "{} steps on 1 and on 2 threads from the same state: {}",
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

/// The process's peak resident set (`VmHWM` of /proc/self/status), KiB; `None` elsewhere.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn same_on_1_and_2_threads(w: &crate::dem::World, steps: u64) -> anyhow::Result<bool> {
    let run = |threads: usize| -> anyhow::Result<crate::dem::Bodies> {
        let mut copy = w.clone();
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?
            .install(|| copy.run(steps))?;
        Ok(copy.bodies().clone())
    };
    let (one, two) = (run(1)?, run(2)?);
    Ok(one.position == two.position && one.velocity == two.velocity)
}
