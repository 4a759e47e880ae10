//! The worker pool: N worker threads, each running one job at a time, and a tokio
//! coordinator that owns the store connection (claims, results, heartbeats with the
//! running jobs' progress records) and the signals. Ctrl-C stops claiming and lets running
//! jobs finish; a second Ctrl-C has them write a checkpoint at their next check and stop
//! (`interrupted`: `resume` goes on from there); a third abandons them (their leases go
//! back to `pending`; their last checkpoints stay). Every store write is one transaction,
//! so the database is consistent whenever the process stops.

use super::progress::Progress;
use super::run_one::JobOutcome;
use super::work_dir::WorkDir;
use super::worker::{Finished, Request, WorkerSetup, work};
use crate::run::checkpoint::{self, StopFlag};
use crate::store::{Claim, Owner, Store};
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;
use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::{mpsc, oneshot};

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
    /// Wall time between two checkpoints of a running job, s (0: none but on a stop).
    pub checkpoint_interval_s: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PoolSummary {
    pub done: usize,
    pub failed: usize,
    /// A first Ctrl-C (or SIGTERM) stopped the claiming.
    pub interrupted: bool,
    /// Jobs stopped with a checkpoint (a second Ctrl-C).
    pub checkpointed: usize,
    /// A third one abandoned the running jobs.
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
    let mut c = Coordinator::open(options)?;
    let (requests, mut incoming) = mpsc::channel::<Request>(options.workers.max(1) * 2);
    for i in 0..options.workers.max(1) {
        let requests = requests.clone();
        let setup = c.setup.clone();
        std::thread::Builder::new()
            .name(format!("worker-{i}"))
            .spawn(move || work(requests, setup))?;
    }
    drop(requests);
    let mut interrupt = signal(SignalKind::interrupt())?;
    let mut terminate = signal(SignalKind::terminate())?;
    let mut heartbeat = tokio::time::interval(HEARTBEAT);
    loop {
        let stop = tokio::select! {
            request = incoming.recv() => match request {
                None => break,
                Some(Request::Claim(reply)) => {
                    c.claim(reply)?;
                    false
                }
                Some(Request::Finished(f)) => {
                    c.finished(&f)?;
                    false
                }
            },
            _ = heartbeat.tick() => {
                c.store.heartbeat(&c.owner, &records_json(&c.setup))?;
                false
            }
            _ = interrupt.recv() => true,
            _ = terminate.recv() => true,
        };
        if stop && c.stop()? {
            break;
        }
    }
    c.progress.finish();
    Ok(c.summary)
}

/// What the coordinator owns: the store connection, the running jobs, the tally and the
/// progress bar.
struct Coordinator<'o> {
    options: &'o PoolOptions,
    owner: Owner,
    store: Store,
    setup: WorkerSetup,
    progress: Progress,
    /// Sample key of each running job: jobs that share a sample wait for each other.
    running: HashMap<i64, String>,
    summary: PoolSummary,
}

impl<'o> Coordinator<'o> {
    /// Opens the store and takes back the jobs of stopped workers, saying so.
    fn open(options: &'o PoolOptions) -> anyhow::Result<Self> {
        let mut store = Store::open(&options.db)?;
        let campaign = options.campaign.as_deref();
        let reclaimed = store.reclaim(campaign)?;
        let (total, finished, failed) = scope_counts(&store, campaign)?;
        let progress = Progress::new(total, finished, failed);
        if reclaimed.expired + reclaimed.dead_owner > 0 {
            progress.say(&format!(
                "reclaimed {} job(s) of a stopped worker ({} expired lease(s), {} gone process(es))",
                reclaimed.expired + reclaimed.dead_owner,
                reclaimed.expired,
                reclaimed.dead_owner
            ));
        }
        let setup = WorkerSetup {
            db: options.db.clone(),
            cache_dir: options.cache_dir.clone(),
            checkpoint_interval_s: options.checkpoint_interval_s,
            stop: StopFlag::default(),
            records: Default::default(),
        };
        Ok(Coordinator {
            options,
            owner: Owner::this_process(),
            store,
            setup,
            progress,
            running: HashMap::new(),
            summary: PoolSummary::default(),
        })
    }

    /// A worker asks for a job: none once stopping, else one whose sample no running job
    /// shares.
    fn claim(&mut self, reply: oneshot::Sender<Claim>) -> anyhow::Result<()> {
        let claim = if self.summary.interrupted {
            Claim::Empty
        } else {
            let busy: Vec<String> = self.running.values().cloned().collect();
            self.store
                .claim(&self.owner, self.options.campaign.as_deref(), &busy)?
        };
        if let Claim::Job(job) = &claim {
            self.running.insert(job.id, job.sample_key.clone());
        }
        // A worker that is gone simply leaves its claim to the heartbeat's end.
        let _ = reply.send(claim);
        Ok(())
    }

    /// A worker is done with a job: its outcome goes to the store (a done job's
    /// checkpoints are removed) and to the tally.
    fn finished(&mut self, f: &Finished) -> anyhow::Result<()> {
        self.running.remove(&f.job.id);
        let owner = &self.owner;
        let stored = match &f.outcome {
            JobOutcome::Done(result) => {
                let json = serde_json::to_value(result).expect("plain data");
                self.store.complete(f.job.id, owner, &json)?
            }
            JobOutcome::Failed(e) => self.store.fail(f.job.id, owner, e)?,
            JobOutcome::Interrupted(why) => {
                let record = f
                    .record
                    .as_ref()
                    .map(|r| serde_json::to_string(r).expect("plain data"));
                self.store
                    .interrupt(f.job.id, owner, why, record.as_deref())?
            }
        };
        match (&f.outcome, stored) {
            (JobOutcome::Done(_), true) => {
                let work = WorkDir::for_campaign(&self.options.db, &f.job.campaign);
                checkpoint::remove(&work.checkpoints(), &f.job.key);
                self.summary.done += 1;
            }
            (JobOutcome::Failed(_), true) => self.summary.failed += 1,
            (JobOutcome::Interrupted(_), true) => self.summary.checkpointed += 1,
            _ => {}
        }
        self.progress.finished(f, stored);
        Ok(())
    }

    /// A Ctrl-C or SIGTERM: the first stops the claiming, the second has the running jobs
    /// checkpoint and stop, the third abandons them. True when the pool stops now.
    fn stop(&mut self) -> anyhow::Result<bool> {
        if self.setup.stop.is_raised() {
            let released = self.store.release(&self.owner)?;
            self.progress.say(&format!(
                "abandoned {released} running job(s): they are pending again, and go on from their last checkpoints"
            ));
            self.summary.abandoned = true;
            return Ok(true);
        }
        if self.summary.interrupted {
            self.setup.stop.raise();
            self.progress.say(&format!(
                "stopping {} running job(s) at their next check with a checkpoint (Ctrl-C again abandons them)",
                self.running.len()
            ));
            return Ok(false);
        }
        self.summary.interrupted = true;
        self.progress.say(&format!(
            "stopping: no new job is claimed; waiting for {} running job(s) (Ctrl-C again stops them with a checkpoint)",
            self.running.len()
        ));
        Ok(false)
    }
}

/// The running jobs' progress records, as JSON, for the heartbeat.
fn records_json(setup: &WorkerSetup) -> Vec<(i64, String)> {
    let records = setup.records.lock().unwrap_or_else(|e| e.into_inner());
    records
        .iter()
        .filter_map(|(id, slot)| {
            let r = slot.lock().unwrap_or_else(|e| e.into_inner()).clone()?;
            Some((*id, serde_json::to_string(&r).expect("plain data")))
        })
        .collect()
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
        out.0 += c.pending + c.running + c.interrupted + c.done + c.failed;
        out.1 += c.done + c.failed;
        out.2 += c.failed;
    }
    Ok(out)
}
