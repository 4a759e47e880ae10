//! The worker pool: N worker threads, each running one job at a time, and a tokio
//! coordinator that owns the store connection (claims, results, heartbeats) and the
//! signals. Ctrl-C stops claiming and lets running jobs finish; a second Ctrl-C abandons
//! them (their leases go back to `pending`). Every store write is one transaction, so the
//! database is consistent whenever the process stops.

use super::progress::Progress;
use super::worker::{Request, work};
use crate::store::{Claim, Owner, Store};
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;
use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::mpsc;

/// Renewal period of the leases (they expire after `store::lease::LEASE_S`).
const HEARTBEAT: Duration = Duration::from_secs(5);

#[derive(Clone, Debug)]
pub struct PoolOptions {
    pub db: PathBuf,
    pub workers: usize,
    /// Only this campaign's jobs; all campaigns when `None`.
    pub campaign: Option<String>,
    /// The sample cache (by convention `.aor-cache/` beside the database).
    pub cache_dir: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PoolSummary {
    pub done: usize,
    pub failed: usize,
    /// A first Ctrl-C (or SIGTERM) stopped the claiming.
    pub interrupted: bool,
    /// A second one abandoned the running jobs.
    pub abandoned: bool,
}

/// The sample cache's place for a database: `.aor-cache/` in the same directory.
pub fn cache_dir_for(db: &std::path::Path) -> PathBuf {
    db.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."))
        .join(".aor-cache")
}

/// Runs the pending jobs of the scope until none is left or the user stops it.
pub fn run_pool(options: &PoolOptions) -> anyhow::Result<PoolSummary> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(coordinate(options))
}

async fn coordinate(options: &PoolOptions) -> anyhow::Result<PoolSummary> {
    let owner = Owner::this_process();
    let mut store = Store::open(&options.db)?;
    let campaign = options.campaign.as_deref();
    let reclaimed = store.reclaim(campaign)?;
    let (total, finished, failed) = scope_counts(&store, campaign)?;
    let mut progress = Progress::new(total, finished, failed);
    if reclaimed.expired + reclaimed.dead_owner > 0 {
        progress.say(&format!(
            "reclaimed {} job(s) of a stopped worker ({} expired lease(s), {} gone process(es))",
            reclaimed.expired + reclaimed.dead_owner,
            reclaimed.expired,
            reclaimed.dead_owner
        ));
    }
    let (requests, mut incoming) = mpsc::channel::<Request>(options.workers.max(1) * 2);
    for i in 0..options.workers.max(1) {
        let requests = requests.clone();
        let cache = options.cache_dir.clone();
        std::thread::Builder::new()
            .name(format!("worker-{i}"))
            .spawn(move || work(requests, cache))?;
    }
    drop(requests);
    let mut interrupt = signal(SignalKind::interrupt())?;
    let mut terminate = signal(SignalKind::terminate())?;
    let mut heartbeat = tokio::time::interval(HEARTBEAT);
    // Sample key of each running job: jobs that share a sample wait for each other.
    let mut running: HashMap<i64, String> = HashMap::new();
    let mut summary = PoolSummary::default();
    loop {
        let stop = tokio::select! {
            request = incoming.recv() => match request {
                None => break,
                Some(Request::Claim(reply)) => {
                    let claim = if summary.interrupted {
                        Claim::Empty
                    } else {
                        let busy: Vec<String> = running.values().cloned().collect();
                        store.claim(&owner, campaign, &busy)?
                    };
                    if let Claim::Job(job) = &claim {
                        running.insert(job.id, job.sample_key.clone());
                    }
                    // A worker that is gone simply leaves its claim to the heartbeat's end.
                    let _ = reply.send(claim);
                    false
                }
                Some(Request::Finished(f)) => {
                    running.remove(&f.job.id);
                    let stored = match &f.outcome {
                        Ok(result) => store.complete(f.job.id, &owner, result)?,
                        Err(e) => store.fail(f.job.id, &owner, e)?,
                    };
                    match (&f.outcome, stored) {
                        (Ok(_), true) => summary.done += 1,
                        (Err(_), true) => summary.failed += 1,
                        _ => {}
                    }
                    progress.finished(&f, stored);
                    false
                }
            },
            _ = heartbeat.tick() => {
                store.heartbeat(&owner)?;
                false
            }
            _ = interrupt.recv() => true,
            _ = terminate.recv() => true,
        };
        if stop {
            if summary.interrupted {
                let released = store.release(&owner)?;
                progress.say(&format!(
                    "abandoned {released} running job(s): they are pending again"
                ));
                summary.abandoned = true;
                break;
            }
            summary.interrupted = true;
            progress.say(&format!(
                "stopping: no new job is claimed; waiting for {} running job(s) (Ctrl-C again abandons them)",
                running.len()
            ));
        }
    }
    progress.finish();
    Ok(summary)
}

/// (jobs in scope, finished ones, failed ones).
fn scope_counts(store: &Store, campaign: Option<&str>) -> anyhow::Result<(usize, usize, usize)> {
    let names: Vec<String> = match campaign {
        Some(c) => vec![c.to_string()],
        None => store.campaigns()?.into_iter().map(|c| c.name).collect(),
    };
    let mut out = (0, 0, 0);
    for name in names {
        let c = store.counts(&name)?;
        out.0 += c.pending + c.running + c.done + c.failed;
        out.1 += c.done + c.failed;
        out.2 += c.failed;
    }
    Ok(out)
}
