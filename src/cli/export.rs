//! `aor-campaign export`: one row per run with its parameters and results.

use super::db_args::DbArgs;
use crate::report::export;
use crate::store::Store;
use std::process::ExitCode;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    Csv,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
    #[arg(long, value_enum)]
    pub format: ExportFormat,
}

pub fn run(args: &ExportArgs) -> anyhow::Result<ExitCode> {
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.db.display()
        );
    }
    let store = Store::open(&args.db.db)?;
    if let Some(name) = &args.campaign {
        // A campaign that is not there is an error, not an empty table.
        crate::report::campaign_rows(&store, name)?;
    }
    let rows = crate::report::job_rows(&store, args.campaign.as_deref())?;
    print!(
        "{}",
        match args.format {
            ExportFormat::Csv => export::csv(&rows),
            ExportFormat::Json => export::json(&rows),
        }
    );
    Ok(ExitCode::SUCCESS)
}
