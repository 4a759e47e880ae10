//! The progress records of a campaign's running and interrupted jobs (and of its jobs out
//! at Slurm), wherever they are kept: the store (local pool) or the work folder (cluster
//! tasks), the newer of the two. `status` and the status page show them.

use super::work_dir::WorkDir;
use crate::run::record::{self, ProgressRecord};
use crate::store::Store;
use serde::Serialize;

#[derive(Serialize)]
pub struct JobProgress {
    pub key: String,
    pub state: String,
    pub record: Option<ProgressRecord>,
}

/// The progress records of the campaign's active jobs: the pool's from the store, a
/// cluster job's from its file, whichever is newer.
pub fn job_progress(
    store: &Store,
    db: &std::path::Path,
    campaign: &str,
) -> anyhow::Result<Vec<JobProgress>> {
    let dir = WorkDir::for_campaign(db, campaign).progress();
    Ok(store
        .active_jobs(campaign)?
        .into_iter()
        .map(|j| {
            let stored = j
                .progress
                .as_deref()
                .and_then(|t| serde_json::from_str::<ProgressRecord>(t).ok());
            let file = record::read(&dir.join(format!("{}.json", j.key)));
            let record = match (stored, file) {
                (Some(a), Some(b)) => Some(if b.updated_at > a.updated_at { b } else { a }),
                (a, b) => a.or(b),
            };
            JobProgress {
                key: j.key,
                state: j.state,
                record,
            }
        })
        .collect())
}
