//! `aor-campaign report`: mean, standard deviation, min and max per group of runs.

use super::db_args::DbArgs;
use crate::report::compare::{Selector, compare};
use crate::report::equivalence::{EquivalenceSpec, equivalence};
use crate::report::shape_regression::{self, DEFAULT_PREDICTORS};
use crate::report::size_effect::size_series;
use crate::report::{Format, analysis_format, build, check_metrics, render};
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
    /// Print the size-effect fit alpha(N) = a + b exp(c N) per device (and other
    /// parameters) of each campaign, with standard errors and alpha(inf).
    #[arg(long)]
    pub fits: bool,
    /// Compare two campaigns or groups, A,B, each CAMPAIGN or CAMPAIGN:PATH=VALUE[:...]
    /// (e.g. quick:wall_speed_factor=1000,quick:wall_speed_factor=10000): difference of
    /// means per device and metric (default aor_deg, wall_s_total), its standard error
    /// and the Welch t-test p-value.
    #[arg(long, value_delimiter = ',')]
    pub compare: Option<Vec<Selector>>,
    /// Equivalence of each value of a parameter to a reference value (two one-sided Welch
    /// tests per device and metric against the margins in FILE, e.g.
    /// campaigns/equivalence/dt-confirm.json).
    #[arg(long, value_name = "FILE")]
    pub equivalence: Option<std::path::PathBuf>,
    /// The report of calibration NAME: the parameters' posterior (mean, sd, correlation),
    /// the targets against the simulated means with the validation's Welch test, the runs
    /// of each round and why it stopped.
    #[arg(long, value_name = "NAME")]
    pub calibration: Option<String>,
    /// Each group's settled runs against a measurement, METRIC=MEAN,SD,N (repeatable; e.g.
    /// aor_jgs_deg=35.3,0.9,50): the difference of means, its standard error and Welch's
    /// two-sided p-value.
    #[arg(long, value_name = "METRIC=MEAN,SD,N")]
    pub measured: Vec<crate::report::measured::Measured>,
    /// Regress these result columns (e.g. aor_deg,aor_jgs_deg) on the grain's shape over
    /// the settled runs of --campaign, per --by group (default: device): coefficients with
    /// 95 % intervals, R², adjusted R², residual std, runs, grains and the
    /// leave-one-grain-out RMS error.
    #[arg(long, value_delimiter = ',', value_name = "Y[,Y2]")]
    pub regress: Option<Vec<String>>,
    /// The predictors of --regress (result columns); given empty or left out:
    /// grain_convexity,grain_sphericity,grain_elongation,grain_flatness.
    #[arg(long, value_delimiter = ',', value_name = "X1,X2,...", num_args = 0..=1, default_missing_value = "")]
    pub on: Option<Vec<String>>,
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
    if let Some(name) = &args.calibration {
        let record = super::calibrate::stored_record(&store, name, &args.db.db)?;
        print!(
            "{}",
            crate::report::calibration::render(&record, args.format)?
        );
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(y) = &args.regress {
        return regress(&store, y, args);
    }
    if args.on.is_some() {
        anyhow::bail!("--on names the predictors of --regress: give --regress Y as well");
    }
    if !args.measured.is_empty() {
        return measured(&store, args);
    }
    if let Some(file) = &args.equivalence {
        return equivalence_report(&store, file, args.format);
    }
    if let Some(sel) = &args.compare {
        return compare_report(&store, sel, args);
    }
    if args.fits {
        return fits(&store, args);
    }
    let reports = build(
        &store,
        args.campaign.as_deref(),
        args.by.as_deref(),
        args.metrics.as_deref(),
    )?;
    print!("{}", render(&reports, args.format));
    Ok(ExitCode::SUCCESS)
}

/// `--equivalence FILE`: each step against the reference value, by two one-sided tests.
fn equivalence_report(
    store: &Store,
    file: &std::path::Path,
    format: crate::report::Format,
) -> anyhow::Result<ExitCode> {
    let spec = EquivalenceSpec::load(file).map_err(anyhow::Error::msg)?;
    let (_, rows) = crate::report::campaign_rows(store, &spec.campaign)?;
    let list = equivalence(&rows, &spec).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    print!("{}", analysis_format::equivalence(&spec, &list, format));
    Ok(ExitCode::SUCCESS)
}

/// `--compare A,B`: the difference of means per device and metric, by Welch.
fn compare_report(store: &Store, sel: &[Selector], args: &ReportArgs) -> anyhow::Result<ExitCode> {
    if sel.len() != 2 {
        anyhow::bail!("--compare takes two selectors A,B, got {}", sel.len());
    }
    let metrics: Vec<String> = match &args.metrics {
        Some(m) => m.clone(),
        None => vec!["aor_deg".into(), "wall_s_total".into()],
    };
    check_metrics(&metrics).map_err(anyhow::Error::msg)?;
    let known = store.campaigns()?;
    for s in sel {
        if !known.iter().any(|c| c.name == s.campaign) {
            anyhow::bail!(
                "--compare: no campaign \"{}\" in {}",
                s.campaign,
                args.db.db.display()
            );
        }
    }
    let rows = crate::report::job_rows(store, None)?;
    for s in sel {
        // A selector that picks no job is a typo, not an empty side.
        if !rows.iter().any(|r| s.matches(r)) {
            anyhow::bail!(
                "--compare {s}: no job of campaign {} has {} (JSON paths into the filled job, values as the job holds them, e.g. quick:wall_speed_factor=1000)",
                s.campaign,
                s.filters
                    .iter()
                    .map(|(p, v)| format!("{p}={v}"))
                    .collect::<Vec<_>>()
                    .join(" and ")
            );
        }
    }
    let list = compare(&rows, &sel[0], &sel[1], &metrics);
    print!(
        "{}",
        analysis_format::compare(&sel[0], &sel[1], &list, args.format)
    );
    Ok(ExitCode::SUCCESS)
}

/// `--fits`: the size-effect fit of each campaign (or of the one asked for).
fn fits(store: &Store, args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let campaigns: Vec<_> = store
        .campaigns()?
        .into_iter()
        .filter(|c| args.campaign.as_deref().is_none_or(|n| n == c.name))
        .collect();
    if campaigns.is_empty() {
        anyhow::bail!("no campaign to fit in {}", args.db.db.display());
    }
    for c in campaigns {
        let rows = crate::report::job_rows(store, Some(&c.name))?;
        print!(
            "{}",
            analysis_format::fits(&c.name, &size_series(&c, &rows), args.format)
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `--measured`: each group against the measurements, by Welch.
fn measured(store: &Store, args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let metrics: Vec<String> = args.measured.iter().map(|m| m.metric.clone()).collect();
    let reports = build(
        store,
        args.campaign.as_deref(),
        args.by.as_deref(),
        Some(&metrics),
    )?;
    let rows = crate::report::measured::against(&reports, &args.measured);
    print!("{}", crate::report::measured::render(&rows, args.format));
    Ok(ExitCode::SUCCESS)
}

/// `--regress Y --on X,...`: each response on the grain's shape, per group.
fn regress(store: &Store, y: &[String], args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let Some(name) = &args.campaign else {
        anyhow::bail!("--regress needs --campaign C");
    };
    let nonempty =
        |v: &[String]| -> Vec<String> { v.iter().filter(|s| !s.is_empty()).cloned().collect() };
    let responses = nonempty(y);
    if responses.is_empty() {
        anyhow::bail!("--regress takes the result columns to explain, e.g. aor_deg,aor_jgs_deg");
    }
    check_metrics(&responses).map_err(anyhow::Error::msg)?;
    let mut on = nonempty(args.on.as_deref().unwrap_or_default());
    if on.is_empty() {
        on = DEFAULT_PREDICTORS.iter().map(|s| s.to_string()).collect();
    }
    let by = args
        .by
        .as_deref()
        .map_or_else(|| vec!["device".to_string()], nonempty);
    let (_, rows) = crate::report::campaign_rows(store, name)?;
    let list = shape_regression::regress(&rows, &by, &responses, &on)
        .map_err(|e| anyhow::anyhow!("--regress, campaign {name}: {e}"))?;
    print!(
        "{}",
        crate::report::regression_format::render(name, &by, &list, args.format)
    );
    Ok(ExitCode::SUCCESS)
}
