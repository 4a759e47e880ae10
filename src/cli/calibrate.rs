//! `aor-campaign calibrate FILE`: find the parameters that reproduce measured targets,
//! round by round through the executor, then print the calibration's report.

use super::db_args::DbArgs;
use super::executor_args::ExecutorArgs;
use crate::calibrate::{self, DriveOptions, Driven};
use crate::report::calibration::{Format, render};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The calibration file (JSON; see calibrations/).
    pub file: PathBuf,
    #[command(flatten)]
    pub db: DbArgs,
    #[command(flatten)]
    pub executor: ExecutorArgs,
    /// Slurm: seconds between two looks for a round's results.
    #[arg(long, default_value_t = 30.0, help_heading = "Slurm executor")]
    pub poll_interval: f64,
    /// How the final report is printed.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

pub fn run(args: &CalibrateArgs) -> anyhow::Result<ExitCode> {
    let executor = args.executor.executor()?;
    if !(args.poll_interval.is_finite() && args.poll_interval > 0.0) {
        anyhow::bail!(
            "--poll-interval must be a positive number of seconds, got {}",
            args.poll_interval
        );
    }
    let cal = calibrate::load(&args.file)?;
    for w in &cal.warnings {
        eprintln!("warning: {}: {w}", args.file.display());
    }
    let options = DriveOptions {
        db: args.db.db.clone(),
        executor,
        poll: Duration::from_secs_f64(args.poll_interval),
    };
    match calibrate::calibrate(&cal, &options)? {
        Driven::Interrupted => {
            eprintln!(
                "calibration {}: interrupted; the finished runs are stored: `aor-campaign calibrate {}` goes on",
                cal.name,
                args.file.display()
            );
            Ok(ExitCode::from(130))
        }
        Driven::Done(record) => {
            print!("{}", render(&record, args.format)?);
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The stored record of calibration `name`, or an error that lists the calibrations there.
pub fn stored_record(
    store: &crate::store::Store,
    name: &str,
    db: &std::path::Path,
) -> anyhow::Result<crate::calibrate::CalibrationRecord> {
    let Some(row) = store.calibration(name)? else {
        let known = store.calibrations()?;
        anyhow::bail!(
            "no calibration \"{name}\" in {} ({})",
            db.display(),
            if known.is_empty() {
                "it has none: run aor-campaign calibrate FILE".to_string()
            } else {
                format!("it has {}", known.join(", "))
            }
        );
    };
    serde_json::from_str(&row.record).map_err(|e| {
        anyhow::anyhow!(
            "calibration {name}: its stored record cannot be read by this version ({e}): run aor-campaign calibrate {} again",
            row.file_path
        )
    })
}
