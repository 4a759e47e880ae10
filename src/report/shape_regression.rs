//! A campaign's settled runs regressed on their grain's shape (`report --regress`, and
//! the R² of `chart shape`): per group (device) and response, the least-squares fit with
//! intervals and the leave-one-grain-out error. A predictor that does not vary within a
//! group is dropped there with a note, so one device's table does not fail the others.

use super::grains::{self, INDICES};
use super::regression::{Logo, Regression, leave_one_group_out, ols, varies};
use super::series::{LeftOut, left_out, metric, split_rows};
use crate::store::JobRow;
use serde::Serialize;

/// The predictors when none are named: the grain's shape indices.
pub const DEFAULT_PREDICTORS: [&str; 4] = INDICES;

/// One group's regression of one response.
#[derive(Clone, Debug, Serialize)]
pub struct ShapeRegression {
    /// The group's label (the device's name, other parameters as `path=value`).
    pub group: String,
    pub response: String,
    /// The predictors fitted, and those dropped as constant in the group.
    pub predictors: Vec<String>,
    pub dropped: Vec<String>,
    /// Settled runs fitted, and their grains.
    pub runs: usize,
    pub grains: usize,
    /// Settled runs without a number in the response or a predictor.
    pub without_values: usize,
    pub left_out: LeftOut,
    pub fit: Option<Regression>,
    /// Leave-one-grain-out errors, by grain label.
    pub logo: Option<Logo>,
    /// Why there is no fit, or no leave-one-grain-out error.
    pub notes: Vec<String>,
}

/// Regresses each response on `predictors` over the settled runs of each group of `by`.
/// An error names a column that no run has a number in.
pub fn regress(
    rows: &[JobRow],
    by: &[String],
    responses: &[String],
    predictors: &[String],
) -> Result<Vec<ShapeRegression>, String> {
    for c in responses.iter().chain(predictors) {
        if !rows.iter().any(|r| metric(r, c).is_some()) {
            return Err(format!(
                "no run has a number in the result column {c} (the grain's shape is in {})",
                INDICES.join(", ")
            ));
        }
    }
    let mut out = Vec::new();
    for (group, runs) in split_rows(rows, by) {
        let settled: Vec<&JobRow> = runs.iter().copied().filter(|r| r.settled()).collect();
        for y in responses {
            out.push(one(&group, left_out(&runs), &settled, y, predictors));
        }
    }
    Ok(out)
}

fn one(
    group: &str,
    left_out: LeftOut,
    settled: &[&JobRow],
    y: &str,
    predictors: &[String],
) -> ShapeRegression {
    let usable: Vec<&JobRow> = settled
        .iter()
        .copied()
        .filter(|r| metric(r, y).is_some() && predictors.iter().all(|p| metric(r, p).is_some()))
        .collect();
    let column = |p: &str| -> Vec<f64> { usable.iter().filter_map(|r| metric(r, p)).collect() };
    let (kept, dropped): (Vec<String>, Vec<String>) =
        predictors.iter().cloned().partition(|p| varies(&column(p)));
    let grain_list = grains::by_grain(&usable);
    let mut s = ShapeRegression {
        group: group.to_string(),
        response: y.to_string(),
        predictors: kept.clone(),
        dropped: dropped.clone(),
        runs: usable.len(),
        grains: grain_list.len(),
        without_values: settled.len() - usable.len(),
        left_out,
        fit: None,
        logo: None,
        notes: Vec::new(),
    };
    if usable.is_empty() {
        s.notes.push(format!(
            "{group}, {y}: no settled run with the values: no fit"
        ));
        return s;
    }
    if !dropped.is_empty() {
        s.notes.push(format!(
            "{group}, {y}: {} constant over the group's runs, dropped",
            dropped.join(", ")
        ));
    }
    if kept.is_empty() {
        s.notes
            .push(format!("{group}, {y}: no predictor varies: no fit"));
        return s;
    }
    let x: Vec<Vec<f64>> = usable
        .iter()
        .map(|r| kept.iter().filter_map(|p| metric(r, p)).collect())
        .collect();
    let yv = column(y);
    match ols(&kept, &x, &yv) {
        Ok(f) => s.fit = Some(f),
        Err(e) => s.notes.push(format!("{group}, {y}: no fit: {e}")),
    }
    let labels: Vec<String> = usable
        .iter()
        .map(|r| {
            let k = grains::key(r);
            grain_list
                .iter()
                .find(|g| g.key == k)
                .map_or(k, |g| g.label.clone())
        })
        .collect();
    if s.fit.is_some() {
        match leave_one_group_out(&kept, &x, &yv, &labels) {
            Ok(l) => s.logo = Some(l),
            Err(e) => s
                .notes
                .push(format!("{group}, {y}: no leave-one-grain-out error: {e}")),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_predictor_constant_in_one_device_is_dropped_there_only() {
        // Plane strain: y = 1 + 2 c exactly over four grains, flatness constant there;
        // axisymmetric: y = 3 − f with c constant. Each device's fit is exact.
        let mut rows = Vec::new();
        for (i, (dev, c, f)) in [
            ("plane-strain", 0.6, 0.5),
            ("plane-strain", 0.7, 0.5),
            ("plane-strain", 0.8, 0.5),
            ("plane-strain", 0.9, 0.5),
            ("axisymmetric", 0.7, 0.2),
            ("axisymmetric", 0.7, 0.4),
            ("axisymmetric", 0.7, 0.6),
            ("axisymmetric", 0.7, 0.9),
        ]
        .into_iter()
        .enumerate()
        {
            let y = if dev == "plane-strain" {
                1.0 + 2.0 * c
            } else {
                3.0 - f
            };
            rows.push(crate::report::series::test_row(
                i as i64,
                json!({ "device": dev }),
                json!({ "status": "settled", "grain_hash": format!("h{}", i % 4),
                        "grain_convexity": c, "grain_flatness": f, "aor_deg": y }),
            ));
        }
        let p = vec!["grain_convexity".to_string(), "grain_flatness".to_string()];
        let out = regress(&rows, &["device".into()], &["aor_deg".into()], &p).unwrap();
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].group, "plane-strain");
        assert_eq!(out[0].dropped, ["grain_flatness"]);
        let f = out[0].fit.as_ref().unwrap();
        assert!((f.coefficients[1].estimate - 2.0).abs() < 1e-12);
        assert_eq!((out[0].runs, out[0].grains), (4, 4));
        assert!(out[0].logo.as_ref().unwrap().rms.unwrap() < 1e-12);
        assert_eq!(out[1].dropped, ["grain_convexity"]);
        let f = out[1].fit.as_ref().unwrap();
        assert!((f.coefficients[1].estimate + 1.0).abs() < 1e-12);
        assert!(out[1].notes[0].contains("grain_convexity constant"));
        let e = regress(&rows, &[], &["aor_deg".into()], &["grain_volume".into()]).unwrap_err();
        assert!(
            e.contains("no run has a number in the result column grain_volume"),
            "{e}"
        );
    }
}
