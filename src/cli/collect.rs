//! `aor-campaign collect`: bring the result files of Slurm workers into the database.
//! `status` and `report` collect first, too.

use super::db_args::DbArgs;
use crate::campaign::collect;
use crate::store::Store;
use std::path::Path;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CollectArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
}

pub fn run(args: &CollectArgs) -> anyhow::Result<ExitCode> {
    if !args.db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.db.display()
        );
    }
    let mut store = Store::open(&args.db.db)?;
    if let Some(name) = &args.campaign {
        crate::report::campaign_rows(&store, name)?;
    }
    let c = collect(&mut store, &args.db.db, args.campaign.as_deref())?;
    let messages = c.messages();
    if messages.is_empty() {
        println!("no result file to collect");
    }
    for m in messages {
        println!("{m}");
    }
    Ok(ExitCode::SUCCESS)
}

/// Collects before a read (`status`, `report`), saying on stderr what happened.
pub fn collect_first(db: &Path, campaign: Option<&str>) -> anyhow::Result<()> {
    let mut store = Store::open(db)?;
    for m in collect(&mut store, db, campaign)?.messages() {
        eprintln!("{m}");
    }
    Ok(())
}
