//! `aor-campaign smoke`: one seed of the campaign files' groups generated at full size, each
//! checked against what it is built to do (docs/physics.md#every-series-settles).

use super::db_args::WorkerArgs;
use crate::campaign;
use crate::smoke::{self, Outcome, SmokeGroup};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Debug, clap::Args)]
pub struct SmokeArgs {
    /// Campaign files [default: every `campaigns/*.json` under the current folder, else the
    /// source tree's].
    pub files: Vec<PathBuf>,
    /// Every group of every file, not only the covering set (one group per distinct
    /// deposition and per file): the longer check before a release.
    #[arg(long)]
    pub all: bool,
    /// Print the groups and what each stands for, without running them.
    #[arg(long)]
    pub list: bool,
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// The outcomes as one JSON array on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &SmokeArgs) -> anyhow::Result<ExitCode> {
    let files = if args.files.is_empty() {
        shipped_campaigns()?
    } else {
        args.files.clone()
    };
    let campaigns = files
        .iter()
        .map(|f| campaign::load(f))
        .collect::<Result<Vec<_>, _>>()?;
    let groups = if args.all {
        smoke::every_group(&campaigns)
    } else {
        smoke::covering_set(&campaigns)
    };
    if args.list {
        if args.json {
            println!("{}", serde_json::to_string_pretty(&groups)?);
        } else {
            print!("{}", list(&groups));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let finished = AtomicUsize::new(0);
    let total = groups.len();
    let outcomes = smoke::run_groups(&groups, args.workers.count(), &|o| {
        let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
        eprintln!("[{k}/{total}] {}", line(o));
    })
    .map_err(anyhow::Error::msg)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&outcomes)?);
    } else {
        print!("{}", table(&outcomes));
    }
    let wrong = outcomes.iter().filter(|o| !o.as_built).count();
    if wrong > 0 {
        eprintln!("smoke: {wrong} of {total} groups did not end as built");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// `campaigns/*.json` under the current folder, else the source tree's.
fn shipped_campaigns() -> anyhow::Result<Vec<PathBuf>> {
    let here = PathBuf::from("campaigns");
    let dir = if here.is_dir() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("campaigns")
    };
    smoke::campaign_files(&dir).map_err(anyhow::Error::msg)
}

fn grains(g: &SmokeGroup) -> String {
    match g.capped_from {
        Some(n) => format!("{} (of {n})", g.job.n_part()),
        None => g.job.n_part().to_string(),
    }
}

fn list(groups: &[SmokeGroup]) -> String {
    let mut out = String::new();
    for g in groups {
        out += &format!(
            "{}: {}  [{} grains, {:?}]\n",
            g.campaign,
            g.label,
            grains(g),
            g.expect
        );
        for s in &g.stands_for {
            out += &format!("    stands for {s}\n");
        }
    }
    out += &format!("{} groups\n", groups.len());
    out
}

fn line(o: &Outcome) -> String {
    format!(
        "{}: {} [{} grains]: {:?}{} after {} steps ({:.3} s simulated, {:.1} s wall), peak overlap {:.3} of limit {:.3}{}",
        o.group.campaign,
        o.group.label,
        grains(&o.group),
        o.ending,
        if o.as_built { "" } else { " (NOT AS BUILT)" },
        o.steps,
        o.sim_time_s,
        o.wall_s,
        o.peak_overlap,
        o.overlap_limit,
        o.reason
            .as_ref()
            .map_or(String::new(), |r| format!(": {r}"))
    )
}

fn table(outcomes: &[Outcome]) -> String {
    let mut out = String::from(
        "| campaign | group | grains | built to | ended | steps | wall s | peak overlap / limit | stands for |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for o in outcomes {
        out += &format!(
            "| {} | {} | {} | {:?} | {:?}{} | {} | {:.1} | {:.3} / {:.3} | {} |\n",
            o.group.campaign,
            o.group.label,
            grains(&o.group),
            o.group.expect,
            o.ending,
            if o.as_built { "" } else { " **NOT AS BUILT**" },
            o.steps,
            o.wall_s,
            o.peak_overlap,
            o.overlap_limit,
            o.group.stands_for.len()
        );
    }
    let wall: f64 = outcomes.iter().map(|o| o.wall_s).sum();
    out += &format!(
        "\n{} groups, {:.0} s of generation in all\n",
        outcomes.len(),
        wall
    );
    out
}
