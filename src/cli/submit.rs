//! `aor-campaign submit FILE`: register a campaign file (idempotent) and run its jobs
//! here, or hand them to Slurm (`--executor slurm`).

use super::db_args::DbArgs;
use super::executor_args::ExecutorArgs;
use super::resume::run_and_print;
use crate::campaign;
use crate::store::Store;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct SubmitArgs {
    /// The campaign file (JSON; see campaigns/).
    pub file: PathBuf,
    #[command(flatten)]
    pub db: DbArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
    /// Register the jobs only; `resume` runs them.
    #[arg(long)]
    pub no_run: bool,
}

pub fn run(args: &SubmitArgs) -> anyhow::Result<ExitCode> {
    // The whole file is expanded and checked before the database is touched.
    let executor = args.executor.executor()?;
    let campaign = campaign::load(&args.file)?;
    for w in &campaign.warnings {
        eprintln!("warning: {}: {w}", args.file.display());
    }
    let mut store = Store::open(&args.db.db)?;
    let r = store.register(&campaign, &args.file.display().to_string())?;
    eprintln!(
        "campaign {}: {} jobs ({} new, {} already registered{})",
        campaign.name,
        campaign.jobs.len(),
        r.added,
        r.kept,
        if r.retired > 0 {
            format!(", {} no longer in the file and retired", r.retired)
        } else {
            String::new()
        }
    );
    drop(store);
    if args.no_run {
        return Ok(ExitCode::SUCCESS);
    }
    run_and_print(&executor, &args.db.db, Some(&campaign.name))
}
