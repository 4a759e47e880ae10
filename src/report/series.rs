//! A campaign's runs as series for charts and fits: one series per combination of the
//! parameters that are not on the x axis (the device among them), one point per x value;
//! only settled runs count, the others are counted as left out.

use super::format::plain;
use super::group::{Group, group_rows};
use crate::json_path;
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

/// Runs left out of a chart or fit, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct LeftOut {
    pub not_settled: usize,
    pub unstable: usize,
    pub failed: usize,
    /// Pending or running.
    pub unfinished: usize,
}

impl LeftOut {
    pub fn add(&mut self, g: &Group) {
        self.not_settled += g.not_settled;
        self.unstable += g.unstable;
        self.failed += g.failed;
        self.unfinished += g.unfinished;
    }

    pub fn absorb(&mut self, o: &LeftOut) {
        self.not_settled += o.not_settled;
        self.unstable += o.unstable;
        self.failed += o.failed;
        self.unfinished += o.unfinished;
    }

    pub fn total(&self) -> usize {
        self.not_settled + self.unstable + self.failed + self.unfinished
    }

    /// "left out: 1 not settled, 0 unstable, 2 failed" (and unfinished when any).
    pub fn describe(&self) -> String {
        let mut s = format!(
            "left out: {} not settled, {} unstable, {} failed",
            self.not_settled, self.unstable, self.failed
        );
        if self.unfinished > 0 {
            s += &format!(", {} unfinished", self.unfinished);
        }
        s
    }
}

/// One x value of a series: the group of its runs, `stats` in the order asked for.
#[derive(Clone, Debug)]
pub struct Point {
    pub x: Value,
    pub group: Group,
}

#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub key: Vec<Value>,
    pub points: Vec<Point>,
}

/// The series parameters: the campaign's varying ones and `device`, without `exclude` and
/// without the job parameter that sets an excluded result column (`sizes` for
/// `size_ratio`, `grain` for a `grain_*` column: a chart against the column is a chart
/// against that parameter).
pub fn series_params(campaign: &CampaignRow, exclude: &[&str]) -> Vec<String> {
    let set_by = |column: &str| match column {
        "size_ratio" => Some("sizes"),
        c if c.starts_with("grain_") => Some("grain"),
        _ => None,
    };
    let mut by = campaign.varying.clone();
    if !by.iter().any(|p| p == "device") {
        by.insert(0, "device".into());
    }
    by.retain(|p| {
        !exclude
            .iter()
            .any(|&x| x == p.as_str() || set_by(x) == Some(p.as_str()))
    });
    by
}

/// A series' label: the device's name alone, the others as `path=value`.
pub fn label(by: &[String], key: &[Value]) -> String {
    let parts: Vec<String> = by
        .iter()
        .zip(key)
        .map(|(p, v)| match p.as_str() {
            "device" => value_text(v),
            _ => format!("{}={}", short_path(p), value_text(v)),
        })
        .collect();
    if parts.is_empty() {
        "all runs".into()
    } else {
        parts.join(", ")
    }
}

/// A parameter value as text: whole numbers without a decimal point.
pub fn value_text(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{x:.0}"),
        Some(x) => format!("{x}"),
        None => plain(v),
    }
}

fn short_path(p: &str) -> &str {
    p.rsplit('.').next().unwrap_or(p)
}

/// Groups `rows` by `by` and `x`, one series per `by` value; points in campaign order.
pub fn series(rows: &[JobRow], by: &[String], x: &str, metrics: &[String]) -> Vec<Series> {
    let mut all: Vec<String> = by.to_vec();
    all.push(x.to_string());
    let mut out: Vec<Series> = Vec::new();
    for g in group_rows(rows, &all, metrics) {
        let mut key = g.values.clone();
        let xv = key.pop().unwrap_or(Value::Null);
        let point = Point { x: xv, group: g };
        match out.iter_mut().find(|s| s.key == key) {
            Some(s) => s.points.push(point),
            None => out.push(Series {
                label: label(by, &key),
                key,
                points: vec![point],
            }),
        }
    }
    out
}

/// A numeric result column of a run.
pub fn metric(row: &JobRow, name: &str) -> Option<f64> {
    row.result.get(name).and_then(Value::as_f64)
}

/// A metric's summary over the settled runs among `runs`.
pub fn settled_summary(runs: &[&JobRow], name: &str) -> Option<super::Summary> {
    let values: Vec<f64> = runs
        .iter()
        .filter(|r| r.settled())
        .filter_map(|r| metric(r, name))
        .collect();
    super::summarize(&values)
}

/// A run's device, as its job names it.
pub fn device(row: &JobRow) -> String {
    json_path::get(&row.job, "device")
        .map(plain)
        .unwrap_or_default()
}

/// The runs by the value of the numeric parameter `x`, ascending (runs without it left out).
pub fn by_value<'a>(runs: &[&'a JobRow], x: &str) -> Vec<(f64, Vec<&'a JobRow>)> {
    let mut out: Vec<(f64, Vec<&JobRow>)> = Vec::new();
    for r in runs {
        let Some(v) = param(r, x) else { continue };
        match out.iter_mut().find(|s| s.0 == v) {
            Some(s) => s.1.push(r),
            None => out.push((v, vec![r])),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// A job parameter (JSON path into the filled job) as a number.
pub fn param(row: &JobRow, path: &str) -> Option<f64> {
    json_path::get(&row.job, path).and_then(Value::as_f64)
}

/// The runs of each series (key by `by`), settled or not, in campaign order.
pub fn split_rows<'a>(rows: &'a [JobRow], by: &[String]) -> Vec<(String, Vec<&'a JobRow>)> {
    let mut out: Vec<(Vec<Value>, Vec<&JobRow>)> = Vec::new();
    for r in rows {
        let key: Vec<Value> = by
            .iter()
            .map(|p| json_path::get(&r.job, p).cloned().unwrap_or(Value::Null))
            .collect();
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => out.push((key, vec![r])),
        }
    }
    out.into_iter().map(|(k, v)| (label(by, &k), v)).collect()
}

/// Left-out counts of a set of runs.
pub fn left_out(rows: &[&JobRow]) -> LeftOut {
    let owned: Vec<JobRow> = rows.iter().map(|r| (*r).clone()).collect();
    let mut l = LeftOut::default();
    for g in group_rows(&owned, &[], &[]) {
        l.add(&g);
    }
    l
}

/// "n = 3 runs per point" or "n = 2–3 runs per point".
pub fn describe_n(ns: impl IntoIterator<Item = usize>) -> String {
    let ns: Vec<usize> = ns.into_iter().collect();
    match (ns.iter().min(), ns.iter().max()) {
        (Some(a), Some(b)) if a == b => format!("n = {a} runs per point"),
        (Some(a), Some(b)) => format!("n = {a}–{b} runs per point"),
        _ => "no settled run".into(),
    }
}

/// A finished run of campaign `c` with this job and result, for the report's unit tests.
#[cfg(test)]
pub(crate) fn test_row(id: i64, job: Value, result: Value) -> JobRow {
    JobRow {
        id,
        campaign: "c".into(),
        key: id.to_string(),
        state: "done".into(),
        attempts: 1,
        seed: id as u64,
        replicate: 0,
        params: serde_json::Map::new(),
        job,
        error: None,
        result: result.as_object().cloned().unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_against_a_result_column_leaves_out_the_parameter_that_sets_it() {
        let campaign = CampaignRow {
            name: "c".into(),
            description: String::new(),
            file_path: String::new(),
            varying: vec!["sizes".into(), "grain".into(), "rho".into()],
        };
        assert_eq!(
            series_params(&campaign, &["size_ratio"]),
            vec!["device", "grain", "rho"]
        );
        assert_eq!(
            series_params(&campaign, &["grain_convexity"]),
            vec!["device", "sizes", "rho"]
        );
        assert_eq!(
            series_params(&campaign, &["rho"]),
            vec!["device", "sizes", "grain"]
        );
    }
}
