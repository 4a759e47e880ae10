//! `aor-campaign plan FILE`: what a campaign will cost before it runs, group by group
//! (docs/performance.md#what-a-campaign-costs).

use super::db_args::{DbArgs, WorkerArgs};
use crate::campaign::{self, pool::cache_dir_for};
use crate::plan::{self, CampaignPlan, RateBook, RateSource, TimesSource};
use crate::store::Store;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The campaign file (JSON; see campaigns/).
    pub file: PathBuf,
    /// Where its runs are stored, if any: their measured costs replace the calibration.
    #[command(flatten)]
    pub db: DbArgs,
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// Also the wall time on a Slurm array of this many tasks (one core each).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub slurm_tasks: Option<u64>,
    /// The estimate as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PlanArgs) -> anyhow::Result<ExitCode> {
    let campaign = campaign::load(&args.file)?;
    let estimate = estimate(
        &campaign,
        &args.db.db,
        args.workers.count(),
        args.slurm_tasks.map(|n| n as usize),
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&estimate)?);
    } else {
        print!("{}", table(&campaign.name, &estimate));
    }
    Ok(ExitCode::SUCCESS)
}

/// The estimate of a campaign file, with its stored runs where the database has them.
pub fn estimate(
    campaign: &campaign::Campaign,
    db: &Path,
    workers: usize,
    slurm_tasks: Option<usize>,
) -> anyhow::Result<CampaignPlan> {
    let cache_dir = cache_dir_for(db);
    let rows = if db.exists() {
        crate::report::job_rows(&Store::open(db)?, Some(&campaign.name))?
    } else {
        Vec::new()
    };
    let (jobs, stored) = plan::from_campaign(campaign, &rows, &cache_dir);
    if RateBook::new(&jobs, &stored, &cache_dir, false).needs_calibration(&jobs) {
        eprintln!("plan: measuring this machine's rates (seconds, once per machine and version)");
    }
    plan::priced(&jobs, &stored, &cache_dir, true, workers, slurm_tasks).map_err(anyhow::Error::msg)
}

/// The one-line summary `submit` and `status` print.
pub fn summary_line(name: &str, p: &CampaignPlan) -> String {
    let slurm = match (p.slurm_tasks, p.slurm_wall_s) {
        (Some(k), Some(w)) => format!(", {} on {k} Slurm tasks", crate::plan::human(w)),
        _ => String::new(),
    };
    format!(
        "plan {name}: {} of {} jobs left, about {:.2} core-hours, {} on {} workers{slurm} (rates from {})",
        p.jobs_left,
        p.jobs,
        p.core_hours_left,
        crate::plan::human(p.wall_s),
        p.workers,
        sources(p)
    )
}

fn sources(p: &CampaignPlan) -> String {
    let mut s: Vec<&str> = p
        .groups
        .iter()
        .map(|g| match g.rates.source {
            RateSource::Calibration => "this machine's calibration",
            RateSource::CampaignRuns => "the campaign's runs",
        })
        .collect();
    s.sort();
    s.dedup();
    s.join(" and ")
}

fn table(name: &str, p: &CampaignPlan) -> String {
    let mut out = format!("{}\n\n", summary_line(name, p));
    let w = p
        .groups
        .iter()
        .map(|g| g.group.chars().count())
        .max()
        .unwrap_or(5)
        .clamp(5, 90);
    out.push_str(&format!(
        "{:<w$} {:>4} {:>6} {:>7} {:>9} {:>7} {:>8} {:>7} {:>10} {:>9} {:>8}  {}\n",
        "group",
        "jobs",
        "grains",
        "spheres",
        "dt (s)",
        "gen (s)",
        "wall (s)",
        "rest (s)",
        "steps",
        "run",
        "core-h",
        "source"
    ));
    for g in &p.groups {
        let times = match g.times_source {
            TimesSource::Model => "model",
            TimesSource::StoredRuns => "stored runs",
        };
        let rates = match g.rates.source {
            RateSource::Calibration => "calibration".to_string(),
            RateSource::CampaignRuns => format!("{} runs", g.rates.runs),
        };
        let (wall, rest) = match g.times_source {
            TimesSource::Model => (
                format!("{:.2}", g.times.wall_travel_s),
                format!("{:.2}", g.times.repose_s),
            ),
            TimesSource::StoredRuns => ("-".into(), format!("{:.2}", g.times.collapse_s())),
        };
        out.push_str(&format!(
            "{:<w$} {:>4} {:>6} {:>7} {:>9.3e} {:>7.2} {:>8} {:>7} {:>10.3e} {:>9} {:>8.3}  times: {times}; rates: {rates}\n",
            truncate(&g.group, w),
            g.jobs,
            g.grains,
            g.spheres,
            g.dt_s,
            g.times.generation_s,
            wall,
            rest,
            g.steps_generation + g.steps_collapse,
            crate::plan::human(g.run_s),
            g.core_hours,
        ));
    }
    let mut rates: Vec<String> = p
        .groups
        .iter()
        .map(|g| {
            let kind = crate::plan::CostKind {
                device: g.device,
                model: g.model,
                solver: g.potential_solver.unwrap_or_default(),
            };
            format!(
                "{}: generation {:.3e} s, collapse {:.3e} s per grain-step",
                kind.label(),
                g.rates.generation_s_per_grain_step,
                g.rates.collapse_s_per_grain_step
            )
        })
        .collect();
    rates.dedup();
    out.push_str(&format!("\nrates (one core): {}\n", rates.join("; ")));
    out
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}
