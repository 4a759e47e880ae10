//! What the status page shows, read from the store: the campaigns with their counts and
//! pace, one campaign's report (with each mean's 95 % confidence interval), charts, runs and
//! progress records, one run with its lease, record and heap profile.

use crate::campaign::records::{JobProgress, job_progress};
use crate::campaign::slurm::queue::{SlurmStatus, slurm_status};
use crate::report::{Report, Summary};
use crate::run::record::ProgressRecord;
use crate::store::{CampaignRow, JobDetail, JobRow, StateCounts, Store, now};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

pub struct CampaignLine {
    pub row: CampaignRow,
    pub counts: StateCounts,
    pub total: usize,
    pub per_hour: Option<f64>,
    pub left_s: Option<f64>,
    /// Only for a campaign handed to Slurm (what `squeue` says of its jobs).
    pub slurm: Option<SlurmStatus>,
}

pub fn campaigns(store: &Store, db: &Path) -> anyhow::Result<Vec<CampaignLine>> {
    let _ = db;
    let mut queue = None;
    store
        .campaigns()?
        .into_iter()
        .map(|row| {
            let counts = store.counts(&row.name)?;
            let (per_hour, left_s) = counts.pace(now());
            Ok(CampaignLine {
                slurm: slurm_status(store, &row.name, &mut queue)?,
                total: counts.done + counts.failed + counts.left() + counts.cancelled,
                row,
                counts,
                per_hour,
                left_s,
            })
        })
        .collect()
}

/// The report's metrics on the page (the full list: `aor-campaign report`).
pub const PAGE_METRICS: [&str; 7] = [
    "aor_deg",
    "aor_jgs_deg",
    "void_ratio_initial",
    "void_ratio_final",
    "coordination_final",
    "lost_particles",
    "wall_s_total",
];

pub struct CampaignView {
    pub line: CampaignLine,
    pub report: Option<Report>,
    /// Per group and metric, the 95 % confidence interval of the mean (Student's t).
    pub intervals: Vec<Vec<Option<(f64, f64)>>>,
    /// (title, SVG document) per chart that applies.
    pub charts: Vec<(String, String)>,
    pub rows: Vec<JobRow>,
    pub progress: Vec<JobProgress>,
}

/// The 95 % confidence interval of a mean, `None` below two values.
pub fn interval_95(s: &Summary) -> Option<(f64, f64)> {
    let std = s.std?;
    let t = StudentsT::new(0.0, 1.0, (s.n - 1) as f64)
        .ok()?
        .inverse_cdf(0.975);
    let half = t * std / (s.n as f64).sqrt();
    Some((s.mean - half, s.mean + half))
}

pub fn campaign(store: &Store, db: &Path, name: &str) -> anyhow::Result<Option<CampaignView>> {
    let Some(line) = campaigns(store, db)?
        .into_iter()
        .find(|c| c.row.name == name)
    else {
        return Ok(None);
    };
    let rows = crate::report::job_rows(store, Some(name))?;
    let metrics: Vec<String> = PAGE_METRICS.iter().map(|m| m.to_string()).collect();
    let report = crate::report::build(store, Some(name), None, Some(&metrics))?
        .into_iter()
        .next();
    let intervals = report
        .iter()
        .flat_map(|r| &r.groups)
        .map(|g| {
            g.stats
                .iter()
                .map(|s| s.as_ref().and_then(interval_95))
                .collect()
        })
        .collect();
    let charts = super::charts::for_campaign(&line.row, &rows);
    Ok(Some(CampaignView {
        progress: job_progress(store, db, name)?,
        line,
        report,
        intervals,
        charts,
        rows,
    }))
}

pub struct RunView {
    pub detail: JobDetail,
    pub record: Option<ProgressRecord>,
    /// The heap's surface profile with the fitted line, for a run measured at rest.
    pub profile_svg: Option<String>,
}

pub fn run(store: &Store, db: &Path, id: i64) -> anyhow::Result<Option<RunView>> {
    let Some(detail) = store.job_detail(id)? else {
        return Ok(None);
    };
    let record = job_progress(store, db, &detail.campaign)?
        .into_iter()
        .find(|p| p.key == detail.key)
        .and_then(|p| p.record);
    let profile_svg = detail
        .result
        .as_ref()
        .and_then(super::charts::profile)
        .and_then(|f| crate::report::chart::svg(&f).ok());
    Ok(Some(RunView {
        detail,
        record,
        profile_svg,
    }))
}
