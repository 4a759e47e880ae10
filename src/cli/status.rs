//! `aor-campaign status`: per campaign, jobs by state, throughput and time left; for a
//! campaign handed to Slurm, its arrays and how many jobs are queued or running there.
//! Collects the result files first.

use super::db_args::DbArgs;
use crate::campaign::slurm::{Queue, TaskState};
use crate::campaign::work_dir::WorkDir;
use crate::run::record::{self, ProgressRecord};
use crate::store::{StateCounts, Store, now};
use serde::Serialize;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// One JSON object per campaign, in a list, on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct CampaignStatus {
    campaign: String,
    total: usize,
    #[serde(flatten)]
    counts: StateCounts,
    /// Finished jobs per hour since the first one started.
    jobs_per_hour: Option<f64>,
    /// At that pace, s.
    time_left_s: Option<f64>,
    /// Only for a campaign submitted with `--executor slurm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    slurm: Option<SlurmStatus>,
    /// Running and interrupted jobs (and jobs out at Slurm that have one) with their
    /// progress records.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    progress: Vec<JobProgress>,
    /// The plan's estimate of the jobs left (from the stored runs, or this machine's
    /// calibration when `plan` measured one), as `aor-campaign plan` gives it.
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<PlanSummary>,
}

#[derive(Serialize)]
struct JobProgress {
    key: String,
    state: String,
    record: Option<ProgressRecord>,
}

#[derive(Serialize)]
struct PlanSummary {
    core_hours_left: f64,
    /// On as many workers as this machine has cores, s.
    wall_s: f64,
    workers: usize,
    #[serde(skip)]
    line: String,
}

/// The jobs without an outcome of a campaign handed to Slurm, by what `squeue` says of
/// their task.
#[derive(Serialize)]
struct SlurmStatus {
    /// Array job ids, oldest first.
    arrays: Vec<String>,
    queued: usize,
    running: usize,
    /// Neither queued nor running nor with a result (e.g. cancelled): `resume --executor
    /// slurm` submits them again.
    not_in_queue: usize,
    /// Why the queue could not be read (then the three counts are 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    queue_error: Option<String>,
}

pub fn run(args: &StatusArgs) -> anyhow::Result<ExitCode> {
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.db.display()
        );
    }
    super::collect::collect_first(&args.db.db, None)?;
    let store = Store::open(&args.db.db)?;
    let mut queue: Option<Result<Queue, String>> = None;
    let mut list = Vec::new();
    for c in store.campaigns()? {
        let slurm = slurm_status(&store, &c.name, &mut queue)?;
        let counts = store.counts(&c.name)?;
        let finished = counts.done + counts.failed;
        let left = counts.pending + counts.running + counts.interrupted;
        let progress = job_progress(&store, &args.db.db, &c.name)?;
        // While jobs run, the pace is measured up to now; afterwards, up to the last one.
        let end = if counts.running > 0 {
            Some(now())
        } else {
            counts.last_finished_at
        };
        let jobs_per_hour = match (counts.first_started_at, end) {
            (Some(a), Some(b)) if b > a && finished > 0 => Some(finished as f64 * 3600.0 / (b - a)),
            _ => None,
        };
        let plan = (left > 0)
            .then(|| plan_summary(&store, &args.db.db, &c.name))
            .flatten();
        list.push(CampaignStatus {
            plan,
            progress,
            campaign: c.name,
            total: finished + left,
            time_left_s: jobs_per_hour.map(|r| left as f64 * 3600.0 / r),
            jobs_per_hour,
            counts,
            slurm,
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&list)?);
        return Ok(ExitCode::SUCCESS);
    }
    if list.is_empty() {
        println!("no campaign in {}", args.db.db.display());
    }
    for s in &list {
        let c = &s.counts;
        println!(
            "{}: {} jobs: {} done, {} running, {} pending, {} failed{}; {}; {}",
            s.campaign,
            s.total,
            c.done,
            c.running,
            c.pending,
            c.failed,
            if c.interrupted > 0 {
                format!(
                    ", {} interrupted (resume goes on from their checkpoints)",
                    c.interrupted
                )
            } else {
                String::new()
            },
            s.jobs_per_hour
                .map_or("no job finished yet".into(), |r| format!("{r:.1} jobs/h")),
            match s.time_left_s {
                _ if c.pending + c.running + c.interrupted == 0 => "complete".to_string(),
                Some(t) => format!("about {} left", super::plan::human(t)),
                None => "time left unknown".into(),
            }
        );
        if let Some(p) = &s.plan {
            println!("  {}", p.line);
        }
        let t = now();
        for j in &s.progress {
            match &j.record {
                Some(r) => println!("  job {}: {}", &j.key[..12], r.line(t)),
                None if j.state != "pending" => {
                    println!(
                        "  job {}: {}, no progress record yet",
                        &j.key[..12],
                        j.state
                    )
                }
                None => {}
            }
        }
        if let Some(q) = &s.slurm {
            println!(
                "  slurm array(s) {}: {}",
                q.arrays.join(", "),
                match &q.queue_error {
                    Some(e) => format!("queue unknown ({e})"),
                    None => format!(
                        "{} job(s) queued, {} running, {} neither (resume --executor slurm submits those again)",
                        q.queued, q.running, q.not_in_queue
                    ),
                }
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The progress records of the campaign's active jobs: the pool's from the store, a
/// cluster job's from its file, whichever is newer.
fn job_progress(
    store: &Store,
    db: &std::path::Path,
    campaign: &str,
) -> anyhow::Result<Vec<JobProgress>> {
    let dir = WorkDir::for_campaign(db, campaign).progress();
    Ok(store
        .active_jobs(campaign)?
        .into_iter()
        .map(|j| {
            let stored = j
                .progress
                .as_deref()
                .and_then(|t| serde_json::from_str::<ProgressRecord>(t).ok());
            let file = record::read(&dir.join(format!("{}.json", j.key)));
            let record = match (stored, file) {
                (Some(a), Some(b)) => Some(if b.updated_at > a.updated_at { b } else { a }),
                (a, b) => a.or(b),
            };
            JobProgress {
                key: j.key,
                state: j.state,
                record,
            }
        })
        .collect())
}

/// The plan of the jobs left, priced without running a calibration (`None` when neither
/// stored runs nor a cached calibration can price them).
fn plan_summary(store: &Store, db: &std::path::Path, campaign: &str) -> Option<PlanSummary> {
    let cache_dir = crate::campaign::pool::cache_dir_for(db);
    let rows = store.job_rows(Some(campaign)).ok()?;
    let (jobs, stored) = crate::plan::from_rows(&rows, &cache_dir);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let p = crate::plan::priced(&jobs, &stored, &cache_dir, false, workers, None).ok()?;
    Some(PlanSummary {
        core_hours_left: p.core_hours_left,
        wall_s: p.wall_s,
        workers,
        line: super::plan::summary_line(campaign, &p),
    })
}

/// `None` for a campaign never handed to Slurm; asks `squeue` once, on the first one that was.
fn slurm_status(
    store: &Store,
    campaign: &str,
    queue: &mut Option<Result<Queue, String>>,
) -> anyhow::Result<Option<SlurmStatus>> {
    let arrays = store.slurm_arrays(campaign)?;
    if arrays.is_empty() {
        return Ok(None);
    }
    let mut out = SlurmStatus {
        arrays: arrays.into_iter().map(|a| a.array_id).collect(),
        queued: 0,
        running: 0,
        not_in_queue: 0,
        queue_error: None,
    };
    match queue.get_or_insert_with(Queue::ask) {
        Err(e) => out.queue_error = Some(e.clone()),
        Ok(q) => {
            for job in store.outstanding(campaign)? {
                let state = match (&job.slurm_array_id, job.slurm_task) {
                    (Some(a), Some(t)) => q.get(a, t),
                    _ => None,
                };
                match state {
                    Some(TaskState::Queued) => out.queued += 1,
                    Some(TaskState::Running) => out.running += 1,
                    None => out.not_in_queue += 1,
                }
            }
        }
    }
    Ok(Some(out))
}
