//! `aor-campaign resume`: run what is pending, or whose worker is gone; with
//! `--executor slurm`, submit again what has no result and is not in Slurm's queue.

use super::db_args::DbArgs;
use super::executor_args::ExecutorArgs;
use crate::campaign::{Executor, Outcome, execute};
use crate::store::Store;
use std::path::Path;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ResumeArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
    #[command(flatten)]
    pub executor: ExecutorArgs,
    /// Also rerun the jobs that failed (no result: a panic, an I/O error).
    #[arg(long)]
    pub retry_failed: bool,
    /// Also run the jobs cancelled from the status page.
    #[arg(long)]
    pub retry_cancelled: bool,
}

pub fn run(args: &ResumeArgs) -> anyhow::Result<ExitCode> {
    let executor = args.executor.executor()?;
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first (aor-campaign submit campaigns/quick.json)",
            args.db.db.display()
        );
    }
    let mut store = Store::open(&args.db.db)?;
    if let Some(name) = &args.campaign
        && !store.campaigns()?.iter().any(|c| &c.name == name)
    {
        anyhow::bail!("no campaign \"{name}\" in {}", args.db.db.display());
    }
    if args.retry_failed {
        let n = store.retry_failed(args.campaign.as_deref())?;
        eprintln!("{n} failed job(s) set to run again");
    }
    if args.retry_cancelled {
        let n = store.retry_cancelled(args.campaign.as_deref())?;
        eprintln!("{n} cancelled job(s) set to run");
    }
    drop(store);
    run_and_print(&executor, &args.db.db, args.campaign.as_deref())
}

/// Runs or submits the jobs and says how it went; exit status 130 when interrupted.
pub fn run_and_print(
    executor: &Executor,
    db: &Path,
    campaign: Option<&str>,
) -> anyhow::Result<ExitCode> {
    match execute(executor, db, campaign)? {
        Outcome::Local(s) => {
            eprintln!(
                "{} job(s) done, {} failed in this run{}",
                s.done,
                s.failed,
                match (s.interrupted, s.checkpointed, s.abandoned) {
                    (_, _, true) => "; interrupted, running jobs abandoned: `resume` runs them from their last checkpoints".to_string(),
                    (true, n, false) if n > 0 => format!("; interrupted, {n} running job(s) stopped with a checkpoint: `resume` goes on from there"),
                    (true, _, false) => "; interrupted: `resume` runs the rest".to_string(),
                    _ => String::new(),
                }
            );
            Ok(if s.interrupted {
                ExitCode::from(130)
            } else {
                ExitCode::SUCCESS
            })
        }
        Outcome::Slurm(dispatches) => {
            for d in dispatches {
                for m in d.collected.messages() {
                    eprintln!("{m}");
                }
                if d.in_queue > 0 {
                    eprintln!(
                        "campaign {}: {} job(s) still queued or running at Slurm, not submitted again",
                        d.campaign, d.in_queue
                    );
                }
                match d.submitted {
                    Some(s) => {
                        eprintln!(
                            "campaign {}: submitted Slurm array {}: {} job(s) in {} task(s), {} per task; script {}",
                            d.campaign,
                            s.array_id,
                            s.jobs,
                            s.tasks,
                            s.per_task,
                            s.script.display()
                        );
                        // The id alone on stdout, as `sbatch --parsable` prints it.
                        println!("{}", s.array_id);
                    }
                    None if d.in_queue == 0 => {
                        eprintln!(
                            "campaign {}: nothing to submit: every job has its outcome",
                            d.campaign
                        )
                    }
                    None => {}
                }
            }
            eprintln!(
                "`aor-campaign status` shows the progress; `collect`, `status` and `report` bring the results in"
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
