//! Flags shared by the campaign commands: the database, the worker count.

use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct DbArgs {
    /// The SQLite database (`submit` and `calibrate` create it, `plan` reads it where it is
    /// there, the other commands need it); the sample cache is `.aor-cache/` beside it.
    #[arg(long, default_value = "aor.sqlite")]
    pub db: PathBuf,
}

#[derive(Debug, Clone, clap::Args)]
pub struct WorkerArgs {
    /// Jobs run side by side, each on one thread (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub workers: Option<u64>,
}

impl WorkerArgs {
    pub fn count(&self) -> usize {
        self.workers.map_or_else(
            || std::thread::available_parallelism().map_or(1, |n| n.get()),
            |n| n as usize,
        )
    }
}
