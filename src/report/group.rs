//! Groups of runs by parameter values, and the statistics of each metric per group. Only
//! settled runs are averaged; not settled, unstable, failed and unfinished jobs are
//! counted apart.

use super::stats::{Summary, summarize};
use crate::json_path;
use crate::run::job::Model;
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
        let key: Vec<Value> = by.iter().map(|p| group_value(row, p)).collect();
        match keys.iter().position(|k| *k == key) {
            Some(i) => members[i].push(row),
            None => {
                keys.push(key);
                members.push(vec![row]);
            }
        }
    }
    let named: Vec<Vec<Value>> = keys
        .iter()
        .map(|k| by.iter().zip(k).map(|(p, v)| shown_value(p, v)).collect())
        .collect();
    // Two different grains under one name keep their whole descriptions apart.
    let shown = (0..keys.len()).map(|i| {
        let clash = (0..keys.len()).any(|o| named[o] == named[i] && keys[o] != keys[i]);
        if clash {
            keys[i].clone()
        } else {
            named[i].clone()
        }
    });
    shown
        .zip(members)
        .map(|(values, rows)| summarize_group(values, &rows, metrics))
        .collect()
}

/// A job path, or else a result column (`grain_name`, `grain_hash`); a job that names no
/// grain has its model's, and one without `sizes` the size ratio 1.
fn group_value(row: &JobRow, path: &str) -> Value {
    let v = json_path::get(&row.job, path)
        .or_else(|| row.result.get(path))
        .cloned()
        .unwrap_or(Value::Null);
    match (path, v) {
        ("grain", Value::Null) => {
            let model = match row.job.get("model").and_then(Value::as_str) {
                Some("potential") => Model::Potential,
                _ => Model::Clump,
            };
            Value::String(model.default_grain().to_string())
        }
        // A run of one size has no size table: its ratio is 1.
        ("size_ratio", Value::Null) if row.job.get("sizes").is_none() => Value::from(1.0),
        (_, v) => v,
    }
}

/// A grouping value as a table shows it: a job's `grain` by its name, its `sizes` by a
/// short label, not their whole descriptions.
fn shown_value(path: &str, value: &Value) -> Value {
    match (path, value) {
        ("grain", Value::Object(o)) => o.get("name").cloned().unwrap_or_else(|| value.clone()),
        ("sizes", Value::Object(_)) => Value::String(crate::scene::SizeSpec::label_of(value)),
        ("sizes", Value::Null) => Value::String("one size".into()),
        _ => value.clone(),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Map, json};

    fn row(job: Value) -> JobRow {
        JobRow {
            id: 0,
            campaign: "c".into(),
            key: "k".into(),
            state: "pending".into(),
            attempts: 0,
            seed: 1,
            replicate: 0,
            params: Map::new(),
            job,
            error: None,
            result: Map::new(),
        }
    }

    #[test]
    fn grains_are_shown_by_name_and_kept_apart_by_description() {
        let a = json!({"name": "dimer", "spheres": [[0, 0, 0, 1], [0, 0, 1, 1]]});
        let b = json!({"name": "dimer", "spheres": [[0, 0, 0, 1], [0, 0, 2, 1]]});
        let rows = vec![
            row(json!({"model": "clump"})),
            row(json!({"model": "potential"})),
            row(json!({"model": "clump", "grain": "sphere"})),
            row(json!({"model": "clump", "grain": {"name": "plate", "spheres": [[0, 0, 0, 1]]}})),
            row(json!({"model": "clump", "grain": a.clone()})),
            row(json!({"model": "clump", "grain": b.clone()})),
        ];
        let shown: Vec<Value> = group_rows(&rows, &["grain".to_string()], &[])
            .into_iter()
            .map(|g| g.values[0].clone())
            .collect();
        assert_eq!(
            shown,
            vec![
                json!("jgs-tetra"),
                json!("jgs-tetra-pp"),
                json!("sphere"),
                json!("plate"),
                a,
                b
            ]
        );
    }

    /// `sizes` is shown by its label, a job without it as one size; `size_ratio`, a result
    /// column, groups a run of one size (which records none) as 1.
    #[test]
    fn sizes_are_shown_by_label_and_one_size_groups_as_ratio_one() {
        let two = json!({"classes": [{"scale": 0.5, "fraction": 1}, {"fraction": 1}]});
        let mut sized = row(json!({"model": "clump", "sizes": two}));
        sized.result.insert("size_ratio".into(), json!(2.0));
        let rows = vec![row(json!({"model": "clump"})), sized];
        let shown = |by: &str| -> Vec<Value> {
            group_rows(&rows, &[by.to_string()], &[])
                .into_iter()
                .map(|g| g.values[0].clone())
                .collect()
        };
        assert_eq!(
            shown("sizes"),
            vec![json!("one size"), json!("2 classes x0.500-x1.000 by mass")]
        );
        assert_eq!(shown("size_ratio"), vec![json!(1.0), json!(2.0)]);
    }
}
