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
        let mut w = dense_packing(n, 1, |step, ratio| {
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
    }
    Ok(ExitCode::SUCCESS)
}
