//! One array task on its node: runs its share of the jobs one after the other and leaves
//! a result file for each. It never opens the database. A job that already has a `done`
//! result file (a requeued or resubmitted task) is not run again; one with a checkpoint
//! goes on from it. On SIGUSR1 (Slurm's warning before the time limit), SIGTERM or
//! SIGINT the running job writes its checkpoint, the task leaves an `interrupted` result
//! file for it and exits without starting the jobs after it.

use super::manifest::Manifest;
use crate::campaign::result_file::{self, FileStatus, ResultFile, host_name};
use crate::campaign::run_one::{JobOutcome, run_one, single_thread_pool};
use crate::campaign::work_dir::WorkDir;
use crate::run::RunOptions;
use crate::run::checkpoint::{self, Checkpointing, StopFlag};
use crate::run::record::ProgressSink;
use crate::store::now;
use anyhow::Context;
use std::path::Path;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TaskSummary {
    pub done: usize,
    pub failed: usize,
    /// Jobs that had a result file already.
    pub skipped: usize,
    /// The job stopped with a checkpoint by a signal (the task then ended).
    pub interrupted: usize,
}

/// Runs task `task` of the task list at `manifest`, each job checkpointing every
/// `checkpoint_interval_s` of wall time.
pub fn run_task(
    manifest: &Path,
    task: usize,
    checkpoint_interval_s: f64,
) -> anyhow::Result<TaskSummary> {
    let m = Manifest::read(manifest).map_err(anyhow::Error::msg)?;
    let Some(keys) = m.tasks.get(task) else {
        anyhow::bail!(
            "{}: no task {task} (it lists {} task(s))",
            manifest.display(),
            m.tasks.len()
        );
    };
    std::fs::create_dir_all(&m.results_dir)
        .with_context(|| format!("creating {}", m.results_dir.display()))?;
    let pool = single_thread_pool().map_err(anyhow::Error::msg)?;
    let stop = StopFlag::default();
    crate::campaign::signals::stop_on_signals(stop.clone())
        .context("installing the signal handlers")?;
    let t = Task {
        work: m.work_dir(),
        host: host_name(),
        array: std::env::var("SLURM_ARRAY_JOB_ID").ok(),
        m: &m,
        task,
        checkpoint_interval_s,
        stop,
    };
    let mut summary = TaskSummary::default();
    for key in keys {
        if has_done_file(&m, key) {
            eprintln!("job {key}: has a result already, not run again");
            summary.skipped += 1;
            continue;
        }
        let started_at = now();
        let outcome = t.run(&pool, key);
        let finished_at = now();
        let file = t.result_file(key, &outcome, started_at, finished_at);
        let path = result_file::write(&m.results_dir, &file)
            .with_context(|| format!("writing the result of job {key}"))?;
        match &outcome {
            JobOutcome::Done(r) => {
                summary.done += 1;
                checkpoint::remove(&t.work.checkpoints(), key);
                let _ = std::fs::remove_file(t.work.progress().join(format!("{key}.json")));
                eprintln!(
                    "job {key}: {:?} in {:.1} s -> {}",
                    r.status,
                    finished_at - started_at,
                    path.display()
                );
            }
            JobOutcome::Failed(e) => {
                summary.failed += 1;
                eprintln!("job {key}: failed: {e} -> {}", path.display());
            }
            JobOutcome::Interrupted(e) => {
                summary.interrupted += 1;
                eprintln!("job {key}: {e} -> {}; the task stops here", path.display());
                break;
            }
        }
    }
    Ok(summary)
}

/// What every job of the task shares: the task list, its work folder, where it runs and
/// the stop flag its signals raise.
struct Task<'m> {
    m: &'m Manifest,
    work: WorkDir,
    host: String,
    array: Option<String>,
    task: usize,
    checkpoint_interval_s: f64,
    stop: StopFlag,
}

impl Task<'_> {
    /// Runs job `key` from its job file, checkpointing and leaving its progress record in
    /// the work folder.
    fn run(&self, pool: &rayon::ThreadPool, key: &str) -> JobOutcome {
        let job_path = self.m.jobs_dir.join(format!("{key}.json"));
        let options = RunOptions {
            cache_dir: Some(self.m.cache_dir.clone()),
            checkpoint: Some(Checkpointing {
                dir: self.work.checkpoints(),
                job_key: key.to_string(),
                interval_s: self.checkpoint_interval_s,
                stop: self.stop.clone(),
            }),
            record: Some(ProgressSink::File(
                self.work.progress().join(format!("{key}.json")),
            )),
            ..RunOptions::default()
        };
        match std::fs::read_to_string(&job_path) {
            Ok(json) => run_one(pool, &json, &options),
            Err(e) => JobOutcome::Failed(format!(
                "cannot read the job file {}: {e}",
                job_path.display()
            )),
        }
    }

    /// The result file of job `key`.
    fn result_file(
        &self,
        key: &str,
        outcome: &JobOutcome,
        started_at: f64,
        finished_at: f64,
    ) -> ResultFile {
        let (status, result, error) = match outcome {
            JobOutcome::Done(r) => (
                FileStatus::Done,
                Some(serde_json::to_value(r).expect("plain data")),
                None,
            ),
            JobOutcome::Failed(e) => (FileStatus::Failed, None, Some(e.clone())),
            JobOutcome::Interrupted(e) => (FileStatus::Interrupted, None, Some(e.clone())),
        };
        ResultFile {
            format: result_file::FORMAT.into(),
            campaign: self.m.campaign.clone(),
            key: key.to_string(),
            status,
            error,
            result,
            started_at,
            finished_at,
            host: self.host.clone(),
            slurm_array_id: self.array.clone(),
            slurm_task: Some(self.task as u32),
        }
    }
}

fn has_done_file(m: &Manifest, key: &str) -> bool {
    [&m.results_dir, &m.collected_dir].iter().any(|dir| {
        result_file::read(&result_file::path_for(dir, key))
            .is_ok_and(|f| f.key == key && f.status == FileStatus::Done)
    })
}
