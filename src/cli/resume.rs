//! `aor-campaign resume`: run what is pending, or whose worker is gone.

use super::db_args::{DbArgs, WorkerArgs};
use crate::campaign::{PoolOptions, cache_dir_for, run_pool};
use crate::store::Store;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ResumeArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// Also rerun the jobs that failed (no result: a panic, an I/O error).
    #[arg(long)]
    pub retry_failed: bool,
}

pub fn run(args: &ResumeArgs) -> anyhow::Result<ExitCode> {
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
    drop(store);
    run_and_print(&PoolOptions {
        db: args.db.db.clone(),
        workers: args.workers.count(),
        campaign: args.campaign.clone(),
        cache_dir: Some(cache_dir_for(&args.db.db)),
    })
}

/// Runs the pool and says how it ended; exit status 130 when interrupted.
pub fn run_and_print(options: &PoolOptions) -> anyhow::Result<ExitCode> {
    let s = run_pool(options)?;
    eprintln!(
        "{} job(s) done, {} failed in this run{}",
        s.done,
        s.failed,
        match (s.interrupted, s.abandoned) {
            (_, true) => "; interrupted, running jobs abandoned: `resume` runs them",
            (true, false) => "; interrupted: `resume` runs the rest",
            _ => "",
        }
    );
    Ok(if s.interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}
