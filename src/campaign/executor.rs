//! Where a campaign's jobs run: the local worker pool (the default) or Slurm job arrays.
//! Both take the jobs the store registered from the same expansion, run them through the
//! same code (`run_one`) and record the same result JSON.

use super::pool::{PoolOptions, PoolSummary, cache_dir_for, run_pool};
use super::slurm::{Dispatch, SlurmOptions, dispatch};
use crate::store::Store;
use std::path::Path;

#[derive(Clone, Debug)]
pub enum Executor {
    /// N worker threads in this process, until nothing is pending; each running job writes
    /// a checkpoint every `checkpoint_interval_s` of wall time.
    Local {
        workers: usize,
        checkpoint_interval_s: f64,
    },
    /// One job array per campaign with outstanding jobs; returns once submitted.
    Slurm(SlurmOptions),
}

#[derive(Clone, Debug)]
pub enum Outcome {
    Local(PoolSummary),
    Slurm(Vec<Dispatch>),
}

/// Runs (local) or submits (Slurm) the outstanding jobs of `campaign`, or of every
/// campaign, of the database at `db`.
pub fn execute(executor: &Executor, db: &Path, campaign: Option<&str>) -> anyhow::Result<Outcome> {
    match executor {
        Executor::Local {
            workers,
            checkpoint_interval_s,
        } => Ok(Outcome::Local(run_pool(&PoolOptions {
            db: db.to_path_buf(),
            workers: *workers,
            campaign: campaign.map(str::to_string),
            cache_dir: Some(cache_dir_for(db)),
            checkpoint_interval_s: *checkpoint_interval_s,
        })?)),
        Executor::Slurm(options) => {
            let mut store = Store::open(db)?;
            let names: Vec<String> = match campaign {
                Some(c) => vec![c.to_string()],
                None => store.campaigns()?.into_iter().map(|c| c.name).collect(),
            };
            let mut out = Vec::new();
            for name in names {
                out.push(dispatch(&mut store, db, &name, options)?);
            }
            Ok(Outcome::Slurm(out))
        }
    }
}
