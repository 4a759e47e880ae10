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
    let r = store.register(&campaign.registration(), &args.file.display().to_string())?;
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
    // A Slurm array runs each task's jobs one after the other, the tasks side by side.
    let (workers, tasks) = match &executor {
        campaign::Executor::Local { workers, .. } => (*workers, None),
        campaign::Executor::Slurm(o) => (
            1,
            Some(campaign.jobs.len().div_ceil(o.jobs_per_task.max(1))),
        ),
    };
    match super::plan::estimate(&campaign, &args.db.db, workers, tasks) {
        Ok(p) => eprintln!("{}", super::plan::summary_line(&campaign.name, &p)),
        Err(e) => eprintln!("plan {}: no estimate ({e})", campaign.name),
    }
    if args.no_run {
        return Ok(ExitCode::SUCCESS);
    }
    run_and_print(&executor, &args.db.db, Some(&campaign.name))
}
