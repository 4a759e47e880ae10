//! `aor-campaign report`: mean, standard deviation, min and max per group of runs.

use super::db_args::DbArgs;
use crate::report::{Format, build, render};
use crate::store::Store;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Group by these job parameters (JSON paths, e.g. device,n_part,contact.phi_pp);
    /// default: the campaign's varying parameters and device.
    #[arg(long, value_delimiter = ',')]
    pub by: Option<Vec<String>>,
    /// Result columns to summarize (e.g. aor_deg,void_ratio_final); default: the study's.
    #[arg(long, value_delimiter = ',')]
    pub metrics: Option<Vec<String>>,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

pub fn run(args: &ReportArgs) -> anyhow::Result<ExitCode> {
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.db.display()
        );
    }
    super::collect::collect_first(&args.db.db, args.campaign.as_deref())?;
    let store = Store::open(&args.db.db)?;
    let reports = build(
        &store,
        args.campaign.as_deref(),
        args.by.as_deref(),
        args.metrics.as_deref(),
    )?;
    print!("{}", render(&reports, args.format));
    Ok(ExitCode::SUCCESS)
}
