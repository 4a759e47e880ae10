//! `export`: one row per run, with its parameters and every result column.

use super::format::{csv_cell, plain};
use crate::store::JobRow;
use crate::store::columns::scalar_columns;
use serde_json::{Value, json};

/// CSV: campaign, key, state, attempts, seed, replicate, the varied parameters (union over
/// the rows), error, then the result's scalar columns and `wall_s_total`.
pub fn csv(rows: &[JobRow]) -> String {
    let mut params: Vec<String> = Vec::new();
    for p in rows.iter().flat_map(|r| r.params.keys()) {
        if !params.contains(p) {
            params.push(p.clone());
        }
    }
    let mut columns = scalar_columns();
    columns.push("wall_s_total");
    let mut header: Vec<String> = ["campaign", "key", "state", "attempts", "seed", "replicate"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend(params.iter().map(|p| format!("param.{p}")));
    header.push("error".into());
    header.extend(columns.iter().map(|c| c.to_string()));
    let mut out = vec![header.join(",")];
    for r in rows {
        let mut row = vec![
            csv_cell(&r.campaign),
            r.key.clone(),
            r.state.clone(),
            r.attempts.to_string(),
            r.seed.to_string(),
            r.replicate.to_string(),
        ];
        row.extend(
            params
                .iter()
                .map(|p| csv_cell(&r.params.get(p).map(plain).unwrap_or_default())),
        );
        row.push(csv_cell(r.error.as_deref().unwrap_or("")));
        row.extend(columns.iter().map(|c| match r.result.get(*c) {
            None | Some(Value::Null) => String::new(),
            Some(v) => csv_cell(&plain(v)),
        }));
        out.push(row.join(","));
    }
    out.join("\n") + "\n"
}

/// JSON: a list of runs, each with its parameters, the filled job and the result columns.
pub fn json(rows: &[JobRow]) -> String {
    let list: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "campaign": r.campaign,
                "key": r.key,
                "state": r.state,
                "attempts": r.attempts,
                "seed": r.seed,
                "replicate": r.replicate,
                "params": r.params,
                "error": r.error,
                "job": r.job,
                "result": if r.result.is_empty() { Value::Null } else { Value::Object(r.result.clone()) },
            })
        })
        .collect();
    serde_json::to_string_pretty(&list).expect("plain data") + "\n"
}
