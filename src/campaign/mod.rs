//! Campaigns: the file schema and its checks, expansion into seeded, keyed jobs, and the
//! worker pool that runs them from the store.

pub mod canonical;
pub mod error;
pub mod expand;
pub mod json_path;
pub mod spec;

pub use error::CampaignError;
pub use expand::{Campaign, ExpandedJob, expand, load};
pub mod pool;
mod progress;
mod worker;

pub use pool::{PoolOptions, PoolSummary, cache_dir_for, run_pool};
