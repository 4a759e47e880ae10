//! The run code both executors share: one job's canonical JSON in, its result (or why there
//! is none) out, alone on a one-thread rayon pool so a result never depends on where or
//! beside what it ran.

use crate::run::{Job, RunError, RunOptions, RunResult, run_job};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// How a job's run ended.
#[derive(Debug)]
pub enum JobOutcome {
    Done(Box<RunResult>),
    /// No result could be produced (a panic, an I/O error, an invalid job).
    Failed(String),
    /// Stopped on purpose after writing its checkpoint: it goes on from there.
    Interrupted(String),
}

/// A one-thread rayon pool for running jobs one at a time.
pub fn single_thread_pool() -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| format!("cannot start a worker's thread pool: {e}"))
}

/// Runs a job given as its canonical JSON on `pool`; a panic becomes an error message.
pub fn run_one(pool: &rayon::ThreadPool, job_json: &str, options: &RunOptions) -> JobOutcome {
    pool.install(|| {
        let parsed = match Job::from_json(job_json) {
            Ok(j) => j,
            Err(e) => return JobOutcome::Failed(e),
        };
        match catch_unwind(AssertUnwindSafe(|| run_job(&parsed, options))) {
            Ok(Ok(result)) => JobOutcome::Done(Box::new(result)),
            Ok(Err(e @ RunError::Interrupted { .. })) => JobOutcome::Interrupted(e.to_string()),
            Ok(Err(e)) => JobOutcome::Failed(e.to_string()),
            Err(panic) => {
                JobOutcome::Failed(format!("the run panicked: {}", panic_message(&*panic)))
            }
        }
    })
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}
