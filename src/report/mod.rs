//! Reports: statistics per group of runs, as a table, Markdown, CSV or JSON; the size-effect
//! fit, comparisons of two groups (Welch), regressions on the grain's shape, and the
//! charts.

pub mod analysis_format;
pub mod calibration;
pub mod chart;
pub mod compare;
pub mod equivalence;
pub mod fit;
pub mod format;
pub mod grains;
pub mod group;
pub mod measured;
pub mod regression;
pub mod regression_format;
pub mod series;
pub mod shape_regression;
pub mod size_effect;
pub mod stats;
pub mod welch;

pub use format::{Format, render};
pub use group::{DEFAULT_METRICS, Group, check_metrics, group_rows};
pub use stats::{Summary, summarize};

use serde::Serialize;

/// One campaign's report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub campaign: String,
    pub by: Vec<String>,
    pub metrics: Vec<String>,
    pub groups: Vec<Group>,
}

pub mod export;

use crate::json_path;
use crate::store::{CampaignRow, JobRow, Store};

/// The store's job rows of `campaign` (or of every campaign) with the defaults that filled
/// jobs leave out put back into each job, so that reports, charts and exports can select on
/// them (`sleep.enabled=false`).
pub fn job_rows(store: &Store, campaign: Option<&str>) -> crate::store::Result<Vec<JobRow>> {
    let mut rows = store.job_rows(campaign)?;
    for r in &mut rows {
        r.job = crate::run::job::with_defaults_shown(std::mem::take(&mut r.job));
    }
    Ok(rows)
}

/// Builds the reports of `campaign` (or of every campaign). `by` defaults to the
/// campaign's varying parameters plus `device`; `metrics` to [`DEFAULT_METRICS`].
pub fn build(
    store: &Store,
    campaign: Option<&str>,
    by: Option<&[String]>,
    metrics: Option<&[String]>,
) -> anyhow::Result<Vec<Report>> {
    let metrics: Vec<String> = match metrics {
        Some(m) => m.to_vec(),
        None => DEFAULT_METRICS.iter().map(|s| s.to_string()).collect(),
    };
    check_metrics(&metrics).map_err(anyhow::Error::msg)?;
    let campaigns = store.campaigns()?;
    let chosen: Vec<_> = campaigns
        .iter()
        .filter(|c| campaign.is_none_or(|n| n == c.name))
        .collect();
    if let (Some(name), true) = (campaign, chosen.is_empty()) {
        let known: Vec<&str> = campaigns.iter().map(|c| c.name.as_str()).collect();
        anyhow::bail!(
            "no campaign \"{name}\" in {}: known campaigns are {}",
            store.path().display(),
            if known.is_empty() {
                "none (submit one first)".into()
            } else {
                known.join(", ")
            }
        );
    }
    let mut out = Vec::new();
    for c in chosen {
        let by: Vec<String> = match by {
            Some(b) => b.to_vec(),
            None => {
                let mut b = c.varying.clone();
                if !b.iter().any(|p| p == "device") {
                    b.insert(0, "device".into());
                }
                b
            }
        };
        let rows = job_rows(store, Some(&c.name))?;
        // A job path, or a result column (`grain_name`, `size_ratio`: a run of one size has
        // none, and groups as 1).
        let column = |p: &str| {
            crate::store::columns::result_columns()
                .iter()
                .any(|c| c.name == p)
        };
        if let Some(missing) = by.iter().find(|p| {
            !rows.is_empty()
                && !column(p)
                && rows.iter().all(|r| json_path::get(&r.job, p).is_none())
        }) {
            anyhow::bail!(
                "--by {missing}: no job of campaign {} has this parameter (a JSON path into the filled job, e.g. device, n_part, contact.phi_pp.normal.mean, or a result column such as grain_name or size_ratio)",
                c.name
            );
        }
        out.push(Report {
            campaign: c.name.clone(),
            groups: group_rows(&rows, &by, &metrics),
            by,
            metrics: metrics.clone(),
        });
    }
    Ok(out)
}

/// The campaign's row and its current jobs; an error naming the known campaigns.
pub fn campaign_rows(store: &Store, name: &str) -> anyhow::Result<(CampaignRow, Vec<JobRow>)> {
    let campaigns = store.campaigns()?;
    let Some(c) = campaigns.iter().find(|c| c.name == name) else {
        let known: Vec<&str> = campaigns.iter().map(|c| c.name.as_str()).collect();
        anyhow::bail!(
            "no campaign \"{name}\" in {}: known campaigns are {}",
            store.path().display(),
            if known.is_empty() {
                "none".into()
            } else {
                known.join(", ")
            }
        );
    };
    Ok((c.clone(), job_rows(store, Some(name))?))
}
