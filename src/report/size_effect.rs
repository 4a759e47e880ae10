//! The size effect of a campaign (docs/physics.md#analyses): the settled runs' `(N, alpha)`
//! per series (the other varying parameters, device included), the fit
//! `alpha(N) = a + b exp(c N)`, and each run's `N_side = (N_part / V_box)^(1/3) L_eta` as
//! the run stored it.

use super::fit::{FitError, SizeFit, fit_size_effect};
use super::series::{LeftOut, left_out, metric, param, series_params, split_rows};
use crate::store::{CampaignRow, JobRow};
use serde::Serialize;

/// One run of a size series.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SizeRun {
    pub n_part: f64,
    pub alpha_deg: f64,
    /// `None` where the stored row has none ([`n_side`]).
    pub n_side: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SizeSeries {
    pub label: String,
    pub runs: Vec<SizeRun>,
    pub left_out: LeftOut,
    /// Settled runs without an angle (no heap, a failed fit).
    pub without_angle: usize,
    #[serde(serialize_with = "fit_or_reason")]
    pub fit: Result<SizeFit, FitError>,
}

fn fit_or_reason<S: serde::Serializer>(
    f: &Result<SizeFit, FitError>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match f {
        Ok(fit) => fit.serialize(s),
        Err(e) => s.serialize_str(&e.to_string()),
    }
}

/// The size series of a campaign, fitted.
pub fn size_series(campaign: &CampaignRow, rows: &[JobRow]) -> Vec<SizeSeries> {
    let by = series_params(campaign, &["n_part"]);
    split_rows(rows, &by)
        .into_iter()
        .map(|(label, group)| {
            let mut runs = Vec::new();
            let mut without_angle = 0;
            for r in group.iter().filter(|r| r.settled()) {
                let n = param(r, "n_part").or_else(|| metric(r, "n_part"));
                match (n, metric(r, "aor_deg")) {
                    (Some(n_part), Some(alpha_deg)) => runs.push(SizeRun {
                        n_part,
                        alpha_deg,
                        n_side: n_side(r),
                    }),
                    _ => without_angle += 1,
                }
            }
            let pts: Vec<(f64, f64)> = runs.iter().map(|r| (r.n_part, r.alpha_deg)).collect();
            SizeSeries {
                label,
                left_out: left_out(&group),
                without_angle,
                fit: fit_size_effect(&pts),
                runs,
            }
        })
        .collect()
}

/// The run's stored `N_side` (`RunResult::n_side`); `None` for a row stored before runs
/// computed it, and where the run has none (no initial void ratio, potential particles).
pub fn n_side(row: &JobRow) -> Option<f64> {
    metric(row, "n_side")
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Map, Value, json};

    fn row(result: Value) -> JobRow {
        JobRow {
            id: 1,
            campaign: "c".into(),
            key: "k".into(),
            state: "done".into(),
            attempts: 1,
            seed: 1,
            replicate: 0,
            params: Map::new(),
            job: json!({"device": "plane-strain", "n_part": 300}),
            error: None,
            result: result.as_object().cloned().unwrap_or_default(),
        }
    }

    #[test]
    fn n_side_is_the_stored_value_and_none_for_a_row_stored_without_it() {
        let stored = row(json!({"n_side": 4.75, "void_ratio_initial": 0.6}));
        assert_eq!(n_side(&stored), Some(4.75));
        let older = row(json!({"void_ratio_initial": 0.6}));
        assert_eq!(n_side(&older), None);
        let none = row(json!({"n_side": null}));
        assert_eq!(n_side(&none), None);
    }
}
