//! The plan's inputs: a campaign's jobs (from its file or from the store), which of them
//! have finished, what their stored runs cost, and the rates to price the rest.

use super::PlanJob;
use super::rates::{CostKind, Rates, StoredCost, calibrated};
use crate::campaign::Campaign;
use crate::run::{Job, generation_key};
use crate::scene::cache;
use crate::store::JobRow;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// A group's label: its varied parameters, `path=value` in the campaign's order.
pub fn group_label<'a>(params: impl IntoIterator<Item = (&'a String, &'a Value)>) -> String {
    let parts: Vec<String> = params
        .into_iter()
        .map(|(k, v)| match v {
            Value::String(s) => format!("{k}={s}"),
            Value::Object(_) if k == "sizes" => {
                format!("{k}={}", crate::scene::SizeSpec::label_of(v))
            }
            other => format!("{k}={other}"),
        })
        .collect();
    if parts.is_empty() {
        "(all jobs)".into()
    } else {
        parts.join(" ")
    }
}

/// A job's entry in the plan; its sample is looked up in `cache_dir`.
fn plan_job(group: String, job: Job, finished: bool, cache_dir: &Path) -> PlanJob {
    let (dt, _) = job.time_step();
    let sample_key = generation_key(&job, dt);
    PlanJob {
        sample_cached: cache::path_for(cache_dir, &sample_key).exists(),
        group,
        job,
        sample_key,
        finished,
    }
}

/// The jobs and stored costs of a campaign: its file's jobs, each matched by key to the
/// store's row when `store` has one.
pub fn from_campaign(
    campaign: &Campaign,
    rows: &[JobRow],
    cache_dir: &Path,
) -> (Vec<PlanJob>, BTreeMap<String, Vec<StoredCost>>) {
    let by_key: BTreeMap<&str, &JobRow> = rows.iter().map(|r| (r.key.as_str(), r)).collect();
    let mut jobs = Vec::new();
    let mut stored: BTreeMap<String, Vec<StoredCost>> = BTreeMap::new();
    for e in &campaign.jobs {
        let group = group_label(&e.params);
        let row = by_key.get(e.key.as_str());
        if let Some(cost) = row.and_then(|r| stored_cost(&e.job, r)) {
            stored.entry(group.clone()).or_default().push(cost);
        }
        let finished = row.is_some_and(|r| r.state == "done" || r.state == "failed");
        jobs.push(plan_job(group, e.job.clone(), finished, cache_dir));
    }
    (jobs, stored)
}

/// The same from the store alone (what `status` has): the campaign's current jobs.
pub fn from_rows(
    rows: &[JobRow],
    cache_dir: &Path,
) -> (Vec<PlanJob>, BTreeMap<String, Vec<StoredCost>>) {
    let mut jobs = Vec::new();
    let mut stored: BTreeMap<String, Vec<StoredCost>> = BTreeMap::new();
    for r in rows {
        let Some(job) = serde_json::to_string(&r.job)
            .ok()
            .and_then(|t| Job::from_json(&t).ok())
            .and_then(|j| j.filled().ok())
            .map(|(j, _)| j)
        else {
            continue;
        };
        let group = group_label(&r.params);
        if let Some(cost) = stored_cost(&job, r) {
            stored.entry(group.clone()).or_default().push(cost);
        }
        let finished = r.state == "done" || r.state == "failed";
        jobs.push(plan_job(group, job, finished, cache_dir));
    }
    (jobs, stored)
}

fn stored_cost(job: &Job, row: &JobRow) -> Option<StoredCost> {
    if row.state != "done" || row.result.is_empty() {
        return None;
    }
    StoredCost::from_columns(job.n_part(), &row.result)
}

/// Where each kind's rates come from (device, model, potential solver): the campaign's own
/// runs of that kind, else the calibration (run now if `calibrate` and not cached; else an
/// error).
#[derive(Clone)]
pub struct RateBook<'a> {
    pub stored: Vec<(CostKind, StoredCost)>,
    pub cache_dir: &'a Path,
    pub calibrate: bool,
}

impl RateBook<'_> {
    pub fn new<'a>(
        jobs: &[PlanJob],
        stored: &BTreeMap<String, Vec<StoredCost>>,
        cache_dir: &'a Path,
        calibrate: bool,
    ) -> RateBook<'a> {
        let kind: BTreeMap<&str, CostKind> = jobs
            .iter()
            .map(|j| (j.group.as_str(), CostKind::of(&j.job)))
            .collect();
        let stored = stored
            .iter()
            .flat_map(|(g, costs)| {
                let k = kind[g.as_str()];
                costs.iter().map(move |c| (k, c.clone()))
            })
            .collect();
        RateBook {
            stored,
            cache_dir,
            calibrate,
        }
    }

    /// Whether pricing `jobs` needs a calibration run that is not cached yet.
    pub fn needs_calibration(&self, jobs: &[PlanJob]) -> bool {
        let cached_only = RateBook {
            calibrate: false,
            ..self.clone()
        };
        jobs.iter()
            .any(|j| cached_only.rates(CostKind::of(&j.job)).is_err())
    }

    pub fn rates(&self, kind: CostKind) -> Result<Rates, String> {
        let own: Vec<StoredCost> = self
            .stored
            .iter()
            .filter(|(k, _)| *k == kind)
            .map(|(_, c)| c.clone())
            .collect();
        if let Some(r) = Rates::from_runs(&own) {
            return Ok(r);
        }
        if self.calibrate {
            calibrated(kind, self.cache_dir)
        } else {
            super::rates::cached(kind, self.cache_dir).ok_or_else(|| {
                "no stored runs and no calibration on this machine yet: run `aor-campaign plan FILE` once".into()
            })
        }
    }
}

/// Prices `jobs` with the rates of `RateBook` (calibrating where `calibrate` allows).
pub fn priced(
    jobs: &[PlanJob],
    stored: &BTreeMap<String, Vec<StoredCost>>,
    cache_dir: &Path,
    calibrate: bool,
    workers: usize,
    slurm_tasks: Option<usize>,
) -> Result<super::CampaignPlan, String> {
    let book = RateBook::new(jobs, stored, cache_dir, calibrate);
    super::plan(jobs, stored, &mut |k| book.rates(k), workers, slurm_tasks)
}
