//! A worker thread: claims a job from the coordinator, runs it alone in a one-thread rayon
//! pool (so a result never depends on the worker count), reports the outcome, repeats.

use super::run_one::{run_one, single_thread_pool};
use crate::run::{RunOptions, RunResult};
use crate::store::{Claim, ClaimedJob};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, oneshot};

/// What a worker asks of the coordinator.
pub enum Request {
    Claim(oneshot::Sender<Claim>),
    Finished(Box<Finished>),
}

pub struct Finished {
    pub job: ClaimedJob,
    /// The result, or why there is none (a panic, an I/O error).
    pub outcome: Result<RunResult, String>,
    pub wall: Duration,
}

/// Waiting time when every pending job shares its sample with a running one.
const BLOCKED_WAIT: Duration = Duration::from_millis(500);

pub fn work(requests: mpsc::Sender<Request>, cache_dir: Option<PathBuf>) {
    let pool = match single_thread_pool() {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("{e}");
            return;
        }
    };
    let options = RunOptions {
        cache_dir,
        ..RunOptions::default()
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
        let outcome = run_one(&pool, &job.job_json, &options);
        let finished = Finished {
            job,
            outcome,
            wall: started.elapsed(),
        };
        if requests
            .blocking_send(Request::Finished(Box::new(finished)))
            .is_err()
        {
            return;
        }
    }
}
