//! Groups of runs by parameter values, and the statistics of each metric per group. Only
//! settled runs are averaged; not settled, unstable, failed and unfinished jobs are
//! counted apart.

use super::stats::{Summary, summarize};
use crate::json_path;
use crate::store::JobRow;
use crate::store::columns::numeric_columns;
use serde::Serialize;
use serde_json::Value;

/// The metrics a report shows unless told otherwise (the quantities of
/// docs/physics.md#series-of-the-study).
pub const DEFAULT_METRICS: &[&str] = &[
    "aor_deg",
    "aor_jgs_deg",
    "void_ratio_initial",
    "void_ratio_final",
    "coordination_initial",
    "coordination_final",
    "lost_particles",
    "mean_stress_pa",
    "phi_mob_deg",
    "wall_s_total",
    "cundall_number",
];

#[derive(Clone, Debug, Serialize)]
pub struct Group {
    /// The grouping parameters' values, in `by` order.
    pub values: Vec<Value>,
    pub settled: usize,
    pub not_settled: usize,
    pub unstable: usize,
    pub failed: usize,
    /// Pending or running.
    pub unfinished: usize,
    /// One per metric, in `metrics` order (`None`: no settled run has a value).
    pub stats: Vec<Option<Summary>>,
}

/// Checks the metric names against the results' numeric columns.
pub fn check_metrics(metrics: &[String]) -> Result<(), String> {
    let known = numeric_columns();
    match metrics.iter().find(|m| !known.contains(&m.as_str())) {
        Some(bad) => Err(format!(
            "unknown metric \"{bad}\": use one of {}",
            known.join(", ")
        )),
        None => Ok(()),
    }
}

/// The groups, in the order their first job has in the campaign.
pub fn group_rows(rows: &[JobRow], by: &[String], metrics: &[String]) -> Vec<Group> {
    let mut keys: Vec<Vec<Value>> = Vec::new();
    let mut members: Vec<Vec<&JobRow>> = Vec::new();
    for row in rows {
        let key: Vec<Value> = by
            .iter()
            .map(|p| {
                // A job path, or else a result column (`grain_name`, `grain_hash`).
                json_path::get(&row.job, p)
                    .or_else(|| row.result.get(p))
                    .cloned()
                    .unwrap_or(Value::Null)
            })
            .collect();
        match keys.iter().position(|k| *k == key) {
            Some(i) => members[i].push(row),
            None => {
                keys.push(key);
                members.push(vec![row]);
            }
        }
    }
    keys.into_iter()
        .zip(members)
        .map(|(values, rows)| summarize_group(values, &rows, metrics))
        .collect()
}

fn summarize_group(values: Vec<Value>, rows: &[&JobRow], metrics: &[String]) -> Group {
    let mut g = Group {
        values,
        settled: 0,
        not_settled: 0,
        unstable: 0,
        failed: 0,
        unfinished: 0,
        stats: Vec::new(),
    };
    let mut settled = Vec::new();
    for row in rows {
        match (
            row.state.as_str(),
            row.result.get("status").and_then(Value::as_str),
        ) {
            ("done", Some("settled")) => {
                g.settled += 1;
                settled.push(*row);
            }
            ("done", Some("not_settled")) => g.not_settled += 1,
            ("done", _) => g.unstable += 1,
            ("failed", _) => g.failed += 1,
            _ => g.unfinished += 1,
        }
    }
    g.stats = metrics
        .iter()
        .map(|m| {
            let values: Vec<f64> = settled
                .iter()
                .filter_map(|r| r.result.get(m).and_then(Value::as_f64))
                .collect();
            summarize(&values)
        })
        .collect();
    g
}
