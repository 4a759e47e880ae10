//! `aor-campaign bench models`: the clump and the potential particle of the study's grain on
//! the same settled scene, alternately, per grain-step.

use crate::bench::Settle;
use crate::bench::models::{Plan, measure};
use crate::bench::models_report::ModelsReport;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ModelsArgs {
    /// Grains of each packing (the same box, contact set and time step for both models).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..))]
    grains: u64,
    /// Rounds; each times both models once, the order reversed every round.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    rounds: u64,
    /// Timed steps of each model per round (the same for both).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    steps: u64,
    /// Threads of the step.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    threads: u64,
    /// Settle each packing with local damping until its kinetic energy is below this
    /// fraction of its peak...
    #[arg(long, default_value_t = 1e-4)]
    settle_ratio: f64,
    /// ...or for at most this much simulated time, s (clumps)...
    #[arg(long, default_value_t = 3.0)]
    settle_max_time: f64,
    /// ...and the potential particles, whose settling costs some tens of times more...
    #[arg(long, default_value_t = 0.6)]
    potential_settle_max_time: f64,
    /// ...then without local damping until the kinetic energy is below this fraction of its
    /// peak and 2,000 steps have gone by without a rebuild of the lists...
    #[arg(long, default_value_t = 1e-6)]
    rest_ratio: f64,
    /// ...or for at most this much more simulated time, s (clumps; 0: skip)...
    #[arg(long, default_value_t = 2.5)]
    rest_max_time: f64,
    /// ...and the potential particles.
    #[arg(long, default_value_t = 0.2)]
    potential_rest_max_time: f64,
    /// Keep the settled packings in this folder (as `bench kernel --packings`): one saved
    /// there with the same model, size and settling is restored instead of settled again.
    #[arg(long)]
    packings: Option<std::path::PathBuf>,
    /// The potential particles' solvers to time, each on a copy of the same packing
    /// (`newton`, `interior-point`; comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "newton")]
    potential_solver: Vec<String>,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
}

impl ModelsArgs {
    /// The plan, or the flag whose value is out of range.
    fn plan(&self) -> anyhow::Result<Plan> {
        let ratio = |flag: &str, v: f64| {
            anyhow::ensure!(
                v > 0.0 && v < 1.0,
                "--{flag} must be a fraction between 0 and 1 (got {v})"
            );
            Ok(v)
        };
        let time = |flag: &str, v: f64| {
            anyhow::ensure!(
                v.is_finite() && v >= 0.0,
                "--{flag} must be a time of 0 s or more (got {v})"
            );
            Ok(v)
        };
        let settle = |max_time: (&str, f64), rest_max_time: (&str, f64)| -> anyhow::Result<_> {
            Ok(Settle {
                ke_ratio: ratio("settle-ratio", self.settle_ratio)?,
                max_time_s: time(max_time.0, max_time.1)?,
                rest_ratio: ratio("rest-ratio", self.rest_ratio)?,
                rest_max_time_s: time(rest_max_time.0, rest_max_time.1)?,
            })
        };
        let solvers = (self.potential_solver.iter())
            .map(|s| {
                serde_json::from_value(serde_json::Value::String(s.clone())).map_err(|_| {
                    anyhow::anyhow!(
                        "--potential-solver: unknown solver `{s}` (known: newton, interior-point)"
                    )
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Plan {
            solvers,
            grains: self.grains as usize,
            rounds: self.rounds as usize,
            steps: self.steps,
            threads: self.threads as usize,
            settle: [
                settle(
                    ("settle-max-time", self.settle_max_time),
                    ("rest-max-time", self.rest_max_time),
                )?,
                settle(
                    ("potential-settle-max-time", self.potential_settle_max_time),
                    ("potential-rest-max-time", self.potential_rest_max_time),
                )?,
            ],
        })
    }
}

pub fn run(a: &ModelsArgs) -> anyhow::Result<ExitCode> {
    let plan = a.plan()?;
    let runs = measure(&plan, a.packings.as_deref())?;
    let report = ModelsReport::new(&plan, &runs);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.text());
    }
    Ok(ExitCode::SUCCESS)
}
