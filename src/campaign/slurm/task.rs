//! One array task on its node: runs its share of the jobs one after the other and leaves
//! a result file for each. It never opens the database. A job that already has a `done`
//! result file (a requeued or resubmitted task) is not run again.

use super::manifest::Manifest;
use crate::campaign::result_file::{self, FileStatus, ResultFile, host_name};
use crate::campaign::run_one::{run_one, single_thread_pool};
use crate::run::RunOptions;
use crate::store::now;
use anyhow::Context;
use std::path::Path;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TaskSummary {
    pub done: usize,
    pub failed: usize,
    /// Jobs that had a result file already.
    pub skipped: usize,
}

/// Runs task `task` of the task list at `manifest`.
pub fn run_task(manifest: &Path, task: usize) -> anyhow::Result<TaskSummary> {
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
    let options = RunOptions {
        cache_dir: Some(m.cache_dir.clone()),
        ..RunOptions::default()
    };
    let host = host_name();
    let array = std::env::var("SLURM_ARRAY_JOB_ID").ok();
    let mut summary = TaskSummary::default();
    for key in keys {
        if has_done_file(&m, key) {
            eprintln!("job {key}: has a result already, not run again");
            summary.skipped += 1;
            continue;
        }
        let job_path = m.jobs_dir.join(format!("{key}.json"));
        let started_at = now();
        let outcome = std::fs::read_to_string(&job_path)
            .map_err(|e| format!("cannot read the job file {}: {e}", job_path.display()))
            .and_then(|json| run_one(&pool, &json, &options));
        let finished_at = now();
        let file = ResultFile {
            format: result_file::FORMAT.into(),
            campaign: m.campaign.clone(),
            key: key.clone(),
            status: if outcome.is_ok() {
                FileStatus::Done
            } else {
                FileStatus::Failed
            },
            error: outcome.as_ref().err().cloned(),
            result: outcome
                .as_ref()
                .ok()
                .map(|r| serde_json::to_value(r).expect("plain data")),
            started_at,
            finished_at,
            host: host.clone(),
            slurm_array_id: array.clone(),
            slurm_task: Some(task as u32),
        };
        let path = result_file::write(&m.results_dir, &file)
            .with_context(|| format!("writing the result of job {key}"))?;
        match &outcome {
            Ok(r) => {
                summary.done += 1;
                eprintln!(
                    "job {key}: {:?} in {:.1} s -> {}",
                    r.status,
                    finished_at - started_at,
                    path.display()
                );
            }
            Err(e) => {
                summary.failed += 1;
                eprintln!("job {key}: failed: {e} -> {}", path.display());
            }
        }
    }
    Ok(summary)
}

fn has_done_file(m: &Manifest, key: &str) -> bool {
    [&m.results_dir, &m.collected_dir].iter().any(|dir| {
        result_file::read(&result_file::path_for(dir, key))
            .is_ok_and(|f| f.key == key && f.status == FileStatus::Done)
    })
}
