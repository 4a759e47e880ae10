//! Runs by grain: a shape study's unit is the grain, not the run, so its charts and its
//! out-of-sample error group the runs by the grain's content (`grain_hash`), named by
//! `grain_name`, with the shape indices each run stores.

use super::series::metric;
use crate::store::JobRow;
use serde_json::Value;

/// The shape indices a shape study regresses on, in [0, 1].
pub const INDICES: [&str; 4] = [
    "grain_convexity",
    "grain_sphericity",
    "grain_elongation",
    "grain_flatness",
];

/// The study's grain, as clumps and as a potential particle.
pub const STUDY_GRAINS: [&str; 2] = ["jgs-tetra", "jgs-tetra-pp"];

/// The runs of one grain, in the order given.
#[derive(Clone, Debug)]
pub struct Grain<'a> {
    /// What identifies it: its hash, else its name.
    pub key: String,
    pub name: String,
    /// Its name, with the hash's first 8 characters where two grains share the name.
    pub label: String,
    pub runs: Vec<&'a JobRow>,
}

impl Grain<'_> {
    /// Whether it is the study's grain.
    pub fn is_study(&self) -> bool {
        STUDY_GRAINS.contains(&self.name.as_str())
    }

    /// A grain-level column (an index, the volume): the first of its runs that has it.
    pub fn value(&self, column: &str) -> Option<f64> {
        self.runs.iter().find_map(|r| metric(r, column))
    }
}

fn text(row: &JobRow, column: &str) -> Option<String> {
    row.result
        .get(column)
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
}

/// A run's grain key (`grain_hash`, else `grain_name`, else "unknown").
pub fn key(row: &JobRow) -> String {
    text(row, "grain_hash")
        .or_else(|| text(row, "grain_name"))
        .unwrap_or_else(|| "unknown".into())
}

/// The runs by grain, grains in the order of their first run.
pub fn by_grain<'a>(runs: &[&'a JobRow]) -> Vec<Grain<'a>> {
    let mut out: Vec<Grain> = Vec::new();
    for r in runs {
        let k = key(r);
        match out.iter_mut().find(|g| g.key == k) {
            Some(g) => g.runs.push(r),
            None => {
                let name = text(r, "grain_name").unwrap_or_else(|| k.clone());
                out.push(Grain {
                    key: k,
                    label: name.clone(),
                    name,
                    runs: vec![r],
                })
            }
        }
    }
    let names: Vec<String> = out.iter().map(|g| g.name.clone()).collect();
    for g in &mut out {
        if names.iter().filter(|n| **n == g.name).count() > 1 {
            let short: String = g.key.chars().take(8).collect();
            g.label = format!("{} [{short}]", g.name);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn runs_group_by_hash_and_shared_names_are_told_apart() {
        let row = |id: i64, name: &str, hash: &str| {
            crate::report::series::test_row(
                id,
                json!({ "device": "plane-strain" }),
                json!({ "status": "settled", "grain_name": name, "grain_hash": hash,
                        "grain_convexity": 0.5 + id as f64 }),
            )
        };
        let rows = [
            row(0, "jgs-tetra", "aaaaaaaaaa"),
            row(1, "mine", "bbbbbbbbbb"),
            row(2, "jgs-tetra", "aaaaaaaaaa"),
            row(3, "mine", "cccccccccc"),
        ];
        let refs: Vec<&JobRow> = rows.iter().collect();
        let g = by_grain(&refs);
        let got: Vec<(&str, usize, bool)> = g
            .iter()
            .map(|g| (g.label.as_str(), g.runs.len(), g.is_study()))
            .collect();
        assert_eq!(
            got,
            [
                ("jgs-tetra", 2, true),
                ("mine [bbbbbbbb]", 1, false),
                ("mine [cccccccc]", 1, false)
            ]
        );
        assert_eq!(g[0].value("grain_convexity"), Some(0.5));
        assert_eq!(g[0].value("grain_volume"), None);
    }
}
