//! `aor-campaign status`: per campaign, jobs by state, throughput and time left; for a
//! campaign handed to Slurm, its arrays and how many jobs are queued or running there.
//! Collects the result files first.

use super::db_args::DbArgs;
use crate::campaign::records::{JobProgress, job_progress};
use crate::campaign::slurm::Queue;
use crate::campaign::slurm::queue::{SlurmStatus, slurm_status};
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
struct PlanSummary {
    core_hours_left: f64,
    /// On as many workers as this machine has cores, s.
    wall_s: f64,
    workers: usize,
    #[serde(skip)]
    line: String,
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
    let list = statuses(&store, &args.db.db)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&list)?);
        return Ok(ExitCode::SUCCESS);
    }
    if list.is_empty() {
        println!("no campaign in {}", args.db.db.display());
    }
    for s in &list {
        for line in text(s, now()) {
            println!("{line}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Every campaign's status, the Slurm queue asked once for all.
fn statuses(store: &Store, db: &std::path::Path) -> anyhow::Result<Vec<CampaignStatus>> {
    let mut queue: Option<Result<Queue, String>> = None;
    let mut list = Vec::new();
    for c in store.campaigns()? {
        let slurm = slurm_status(store, &c.name, &mut queue)?;
        let counts = store.counts(&c.name)?;
        let finished = counts.done + counts.failed;
        let left = counts.left();
        let progress = job_progress(store, db, &c.name)?;
        let (jobs_per_hour, time_left_s) = counts.pace(now());
        let plan = (left > 0)
            .then(|| plan_summary(store, db, &c.name))
            .flatten();
        list.push(CampaignStatus {
            plan,
            progress,
            campaign: c.name,
            total: finished + left + counts.cancelled,
            time_left_s,
            jobs_per_hour,
            counts,
            slurm,
        });
    }
    Ok(list)
}

/// A campaign's status as text: the counts, pace and time left; the plan; each job's
/// progress (ages at `t`); the Slurm arrays.
fn text(s: &CampaignStatus, t: f64) -> Vec<String> {
    let c = &s.counts;
    let mut lines = vec![format!(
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
            Some(t) => format!("about {} left", crate::plan::human(t)),
            None => "time left unknown".into(),
        }
    )];
    if let Some(p) = &s.plan {
        lines.push(format!("  {}", p.line));
    }
    for j in &s.progress {
        match &j.record {
            Some(r) => lines.push(format!("  job {}: {}", &j.key[..12], r.line(t))),
            None if j.state != "pending" => lines.push(format!(
                "  job {}: {}, no progress record yet",
                &j.key[..12],
                j.state
            )),
            None => {}
        }
    }
    if let Some(q) = &s.slurm {
        lines.push(format!(
            "  slurm array(s) {}: {}",
            q.arrays.join(", "),
            match &q.queue_error {
                Some(e) => format!("queue unknown ({e})"),
                None => format!(
                    "{} job(s) queued, {} running, {} neither (resume --executor slurm submits those again)",
                    q.queued, q.running, q.not_in_queue
                ),
            }
        ));
    }
    lines
}

/// The plan of the jobs left, priced without running a calibration (`None` when neither
/// stored runs nor a cached calibration can price them).
fn plan_summary(store: &Store, db: &std::path::Path, campaign: &str) -> Option<PlanSummary> {
    let cache_dir = crate::campaign::pool::cache_dir_for(db);
    let rows = crate::report::job_rows(store, Some(campaign)).ok()?;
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
