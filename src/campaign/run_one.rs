//! The run code both executors share: one job's canonical JSON in, its result (or why there
//! is none) out, alone on a one-thread rayon pool so a result never depends on where or
//! beside what it ran.

use crate::run::{Job, RunOptions, RunResult, run_job};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A one-thread rayon pool for running jobs one at a time.
pub fn single_thread_pool() -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| format!("cannot start a worker's thread pool: {e}"))
}

/// Runs a job given as its canonical JSON on `pool`; a panic becomes an error message.
pub fn run_one(
    pool: &rayon::ThreadPool,
    job_json: &str,
    options: &RunOptions,
) -> Result<RunResult, String> {
    pool.install(|| {
        let parsed = Job::from_json(job_json)?;
        match catch_unwind(AssertUnwindSafe(|| run_job(&parsed, options))) {
            Ok(Ok(result)) => Ok(result),
            Ok(Err(e)) => Err(e.to_string()),
            Err(panic) => Err(format!("the run panicked: {}", panic_message(&*panic))),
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
