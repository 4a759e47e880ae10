//! A round's runs as campaign jobs: the calibration's base with the round's parameter
//! values and seeds, expanded by the campaign code (so keys, defaults and checks are those
//! of any campaign), and the whole calibration as one campaign for the store.

use super::file::CalibrationFile;
use crate::campaign::canonical::sha256_hex;
use crate::campaign::{CampaignError, ExpandedJob, expand};
use serde_json::{Value, json};

/// The values a round's points are run at: rounded to 10^-5 of each parameter's range
/// (what a job file shows is what ran), inside the bounds.
pub fn rounded(cal: &CalibrationFile, point: &[f64]) -> Vec<f64> {
    point
        .iter()
        .zip(&cal.settings.parameters)
        .map(|(&x, p)| {
            let decimals = (-((p.hi - p.lo) * 1e-5).log10()).ceil().max(0.0) as i32;
            let scale = 10f64.powi(decimals);
            ((x * scale).round() / scale).clamp(p.lo, p.hi)
        })
        .collect()
}

/// The jobs of `points`, each on every one of `seeds`, point-major: job `i * seeds.len()
/// + j` is point `i` on seed `j`.
pub fn round_jobs(
    cal: &CalibrationFile,
    round: usize,
    points: &[Vec<f64>],
    seeds: &[u64],
) -> Result<Vec<ExpandedJob>, CampaignError> {
    let paths = cal.paths();
    let values: Vec<Value> = points
        .iter()
        .map(|p| {
            if paths.len() == 1 {
                json!(p[0])
            } else {
                json!(p)
            }
        })
        .collect();
    let axis = if paths.len() == 1 {
        json!({ "param": paths[0], "values": values })
    } else {
        json!({ "params": paths, "values": values })
    };
    let text = json!({
        "name": cal.name,
        "base": cal.base,
        "vary": [axis],
        "seeds": seeds,
    })
    .to_string();
    let file = format!("{} (round {round})", cal.file);
    let campaign = expand(&file, &text)?;
    Ok(campaign.jobs)
}

/// Every run of the calibration so far as one campaign named after it, in the order the
/// rounds asked for them.
pub fn as_campaign(cal: &CalibrationFile, jobs: &[ExpandedJob]) -> crate::campaign::Campaign {
    let jobs = jobs
        .iter()
        .enumerate()
        .map(|(position, j)| ExpandedJob {
            position,
            ..j.clone()
        })
        .collect();
    crate::campaign::Campaign {
        name: cal.name.clone(),
        kind: crate::store::CampaignKind::Calibration,
        description: if cal.description.is_empty() {
            format!("the runs of calibration {}", cal.name)
        } else {
            cal.description.clone()
        },
        file_hash: sha256_hex(&cal.content),
        content: cal.content.clone(),
        varying: cal.paths(),
        jobs,
        warnings: Vec::new(),
    }
}
