//! A worker thread: claims a job from the coordinator, runs it alone in a one-thread rayon
//! pool (so a result never depends on the worker count) with its checkpoints in the
//! campaign's work folder and its progress record where the coordinator reads it, reports
//! the outcome, repeats.

use super::run_one::{JobOutcome, run_one, single_thread_pool};
use super::work_dir::WorkDir;
use crate::run::RunOptions;
use crate::run::checkpoint::{Checkpointing, StopFlag};
use crate::run::record::{ProgressRecord, ProgressSink};
use crate::store::{Claim, ClaimedJob};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, oneshot};

/// What a worker asks of the coordinator.
pub enum Request {
    Claim(oneshot::Sender<Claim>),
    Finished(Box<Finished>),
}

pub struct Finished {
    pub job: ClaimedJob,
    pub outcome: JobOutcome,
    pub wall: Duration,
    /// The run's last progress record.
    pub record: Option<ProgressRecord>,
}

/// A running job's progress record, as its worker leaves it for the coordinator.
pub type RecordSlot = Arc<Mutex<Option<ProgressRecord>>>;

/// What every worker of a pool shares.
#[derive(Clone)]
pub struct WorkerSetup {
    pub db: PathBuf,
    pub cache_dir: Option<PathBuf>,
    pub checkpoint_interval_s: f64,
    /// Raised on the second Ctrl-C: running jobs checkpoint and stop.
    pub stop: StopFlag,
    /// The progress record of each running job (by job id), read at each heartbeat.
    pub records: Arc<Mutex<std::collections::HashMap<i64, RecordSlot>>>,
}

/// Waiting time when every pending job shares its sample with a running one.
const BLOCKED_WAIT: Duration = Duration::from_millis(500);

pub fn work(requests: mpsc::Sender<Request>, setup: WorkerSetup) {
    let pool = match single_thread_pool() {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("{e}");
            return;
        }
    };
    loop {
        let (reply, answer) = oneshot::channel();
        if requests.blocking_send(Request::Claim(reply)).is_err() {
            return;
        }
        let job = match answer.blocking_recv() {
            Ok(Claim::Job(job)) => *job,
            Ok(Claim::Blocked) => {
                std::thread::sleep(BLOCKED_WAIT);
                continue;
            }
            Ok(Claim::Empty) | Err(_) => return,
        };
        let started = Instant::now();
        let slot = Arc::new(Mutex::new(None));
        setup
            .records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(job.id, slot.clone());
        let options = RunOptions {
            cache_dir: setup.cache_dir.clone(),
            checkpoint: Some(Checkpointing {
                dir: WorkDir::for_campaign(&setup.db, &job.campaign).checkpoints(),
                job_key: job.key.clone(),
                interval_s: setup.checkpoint_interval_s,
                stop: setup.stop.clone(),
            }),
            record: Some(ProgressSink::Shared(slot.clone())),
            ..RunOptions::default()
        };
        let outcome = run_one(&pool, &job.job_json, &options);
        setup
            .records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&job.id);
        let record = slot.lock().unwrap_or_else(|e| e.into_inner()).take();
        let finished = Finished {
            job,
            outcome,
            wall: started.elapsed(),
            record,
        };
        if requests
            .blocking_send(Request::Finished(Box::new(finished)))
            .is_err()
        {
            return;
        }
    }
}
