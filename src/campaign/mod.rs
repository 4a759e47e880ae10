//! Campaigns: the file schema and its checks, expansion into seeded, keyed jobs, and the
//! executors that run them: the local worker pool, or Slurm job arrays whose workers leave
//! result files that `collect` brings into the store.

pub mod canonical;
pub mod collect;
pub mod error;
pub mod executor;
pub mod expand;
pub mod records;
pub mod result_file;
pub mod run_one;
pub mod signals;
pub mod slurm;
pub mod spec;
pub mod work_dir;

pub use collect::{Collected, collect};
pub use error::{CampaignError, read_file};
pub use executor::{Executor, Outcome, execute};
pub use expand::{Campaign, ExpandedJob, expand, load};
pub mod pool;
mod progress;
mod worker;

pub use pool::{PoolOptions, PoolSummary, cache_dir_for, run_pool};
