//! `aor-campaign worker --task I`: one Slurm array task (the sbatch script runs it). Runs
//! its share of the jobs and leaves a result file per job; never opens the database.

use crate::campaign::slurm::run_task;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct WorkerArgs {
    /// The submission's task list (`<campaign>.work/submit-<n>.tasks.json`).
    #[arg(long)]
    pub manifest: PathBuf,
    /// The array task index (the script passes $SLURM_ARRAY_TASK_ID).
    #[arg(long)]
    pub task: usize,
    #[command(flatten)]
    pub checkpoint: super::executor_args::CheckpointArgs,
}

pub fn run(args: &WorkerArgs) -> anyhow::Result<ExitCode> {
    let s = run_task(&args.manifest, args.task, args.checkpoint.interval_s()?)?;
    eprintln!(
        "task {}: {} job(s) done, {} failed, {} had a result already{}",
        args.task,
        s.done,
        s.failed,
        s.skipped,
        if s.interrupted > 0 {
            "; stopped by a signal with the running job's checkpoint: `resume --executor slurm` goes on"
        } else {
            ""
        }
    );
    Ok(if s.failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}
