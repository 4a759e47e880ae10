//! `aor-campaign status`: per campaign, jobs by state, throughput and time left.

use super::db_args::DbArgs;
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
}

pub fn run(args: &StatusArgs) -> anyhow::Result<ExitCode> {
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.db.display()
        );
    }
    let store = Store::open(&args.db.db)?;
    let mut list = Vec::new();
    for c in store.campaigns()? {
        let counts = store.counts(&c.name)?;
        let finished = counts.done + counts.failed;
        let left = counts.pending + counts.running;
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
        list.push(CampaignStatus {
            campaign: c.name,
            total: finished + left,
            time_left_s: jobs_per_hour.map(|r| left as f64 * 3600.0 / r),
            jobs_per_hour,
            counts,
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
            "{}: {} jobs: {} done, {} running, {} pending, {} failed; {}; {}",
            s.campaign,
            s.total,
            c.done,
            c.running,
            c.pending,
            c.failed,
            s.jobs_per_hour
                .map_or("no job finished yet".into(), |r| format!("{r:.1} jobs/h")),
            match s.time_left_s {
                _ if c.pending + c.running == 0 => "complete".to_string(),
                Some(t) => format!("about {} left", human(t)),
                None => "time left unknown".into(),
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
