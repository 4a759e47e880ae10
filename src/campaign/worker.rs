//! A worker thread: claims a job from the coordinator, runs it alone in a one-thread rayon
//! pool (so a result never depends on the worker count), reports the outcome, repeats.

use crate::run::{Job, RunOptions, RunResult, run_job};
use crate::store::{Claim, ClaimedJob};
use std::panic::{AssertUnwindSafe, catch_unwind};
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
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("cannot start a worker's thread pool: {e}");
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
        let outcome = pool.install(|| run_claimed(&job, &options));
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

fn run_claimed(job: &ClaimedJob, options: &RunOptions) -> Result<RunResult, String> {
    let parsed = Job::from_json(&job.job_json)?;
    match catch_unwind(AssertUnwindSafe(|| run_job(&parsed, options))) {
        Ok(Ok(result)) => Ok(result),
        Ok(Err(e)) => Err(e.to_string()),
        Err(panic) => Err(format!("the run panicked: {}", panic_message(&*panic))),
    }
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}
