//! The results table's columns: each scalar field of a run result (by its JSON name) has
//! its own column, the structured ones are JSON text, and the whole result is kept too.
//! Which field is which comes from the result's declaration: [`columns_from_schema`]
//! classifies the properties of its JSON Schema, and `result_columns.json` keeps that
//! list in the table's order (`tests/campaign_store.rs` fails while it is stale and
//! rewrites it under `AOR_UPDATE_COLUMNS=1`), so the store needs no run code.

use rusqlite::Transaction;
use rusqlite::types::Value as Sql;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::LazyLock;

/// How a result field is kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnKind {
    /// A number (integer or real) in its own column.
    Number,
    /// A string in its own column.
    Text,
    /// A flag in its own column (0 or 1).
    Bool,
    /// A structured field (object, list, or a choice of them), as JSON text.
    Json,
}

/// One result field and how its column keeps it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    pub name: String,
    pub kind: ColumnKind,
}

/// Every result column, in the table's order.
pub fn result_columns() -> &'static [Column] {
    static COLUMNS: LazyLock<Vec<Column>> = LazyLock::new(|| {
        serde_json::from_str(include_str!("result_columns.json")).expect("the column list")
    });
    &COLUMNS
}

/// The scalar columns (numbers, strings, flags), in the table's order.
pub fn scalar_columns() -> Vec<&'static str> {
    of_kind(|k| k != ColumnKind::Json)
}

/// The structured columns, stored as JSON text.
pub fn json_columns() -> Vec<&'static str> {
    of_kind(|k| k == ColumnKind::Json)
}

/// Numeric columns a report can average: the number columns, and `wall_s_total` (a
/// generated column: the three phases' wall times).
pub fn numeric_columns() -> Vec<&'static str> {
    let mut out = of_kind(|k| k == ColumnKind::Number);
    out.push("wall_s_total");
    out
}

fn of_kind(keep: impl Fn(ColumnKind) -> bool) -> Vec<&'static str> {
    result_columns()
        .iter()
        .filter(|c| keep(c.kind))
        .map(|c| c.name.as_str())
        .collect()
}

/// The columns of a result's JSON Schema (as `schemars` writes it: `$defs` and `$ref`,
/// a nullable field as a type list or an `anyOf` with `null`), in the schema's order:
/// each top-level property, a number, string or flag when every value it may take is one
/// (or null), structured otherwise.
pub fn columns_from_schema(schema: &Value) -> Result<Vec<Column>, String> {
    let props = schema
        .get("properties")
        .and_then(Value::as_object)
        .ok_or("the schema has no properties")?;
    props
        .iter()
        .map(|(name, s)| {
            Ok(Column {
                name: name.clone(),
                kind: kind_of(schema, s).map_err(|e| format!("{name}: {e}"))?,
            })
        })
        .collect()
}

/// The kind of the values `s` allows; `root` holds the definitions its references name.
fn kind_of(root: &Value, s: &Value) -> Result<ColumnKind, String> {
    if let Some(r) = s.get("$ref").and_then(Value::as_str) {
        let name = r.strip_prefix("#/$defs/").ok_or(format!("reference {r}"))?;
        let def = root
            .pointer(&format!("/$defs/{name}"))
            .ok_or(format!("no definition {name}"))?;
        return kind_of(root, def);
    }
    for key in ["anyOf", "oneOf"] {
        if let Some(alts) = s.get(key).and_then(Value::as_array) {
            let kinds: Vec<ColumnKind> = alts
                .iter()
                .filter(|a| a.get("type").and_then(Value::as_str) != Some("null"))
                .map(|a| kind_of(root, a))
                .collect::<Result<_, _>>()?;
            return Ok(match kinds.as_slice() {
                [k, rest @ ..] if rest.iter().all(|r| r == k) => *k,
                _ => ColumnKind::Json,
            });
        }
    }
    let types: Vec<&str> = match s.get("type") {
        Some(Value::String(t)) => vec![t.as_str()],
        Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).collect(),
        _ => return Ok(ColumnKind::Json),
    };
    let kinds: Vec<ColumnKind> = types
        .into_iter()
        .filter(|t| *t != "null")
        .map(|t| match t {
            "number" | "integer" => ColumnKind::Number,
            "string" => ColumnKind::Text,
            "boolean" => ColumnKind::Bool,
            _ => ColumnKind::Json,
        })
        .collect();
    Ok(match kinds.as_slice() {
        [k] => *k,
        _ => ColumnKind::Json,
    })
}

/// Inserts a result from its JSON (as `simulate --json` prints it and a result file holds
/// it): both executors' results reach the table through here.
pub(super) fn insert_result_json(
    tx: &Transaction<'_>,
    job_id: i64,
    json: &Value,
    recorded_at: f64,
) -> rusqlite::Result<()> {
    let mut names = vec!["job_id"];
    let mut values = vec![Sql::Integer(job_id)];
    for c in result_columns() {
        let v = json.get(&c.name).unwrap_or(&Value::Null);
        names.push(c.name.as_str());
        values.push(match c.kind {
            ColumnKind::Json => Sql::Text(v.to_string()),
            _ => to_sql(v),
        });
    }
    names.extend(["result_json", "recorded_at"]);
    values.push(Sql::Text(json.to_string()));
    values.push(Sql::Real(recorded_at));
    let marks: Vec<String> = (1..=names.len()).map(|i| format!("?{i}")).collect();
    let sql = format!(
        "INSERT INTO results ({}) VALUES ({})",
        names.join(", "),
        marks.join(", ")
    );
    tx.execute(&sql, rusqlite::params_from_iter(values))?;
    Ok(())
}

fn to_sql(v: &Value) -> Sql {
    match v {
        Value::Null => Sql::Null,
        Value::Bool(b) => Sql::Integer(i64::from(*b)),
        Value::Number(n) => n
            .as_i64()
            .map(Sql::Integer)
            .unwrap_or_else(|| Sql::Real(n.as_f64().unwrap_or(f64::NAN))),
        Value::String(s) => Sql::Text(s.clone()),
        other => Sql::Text(other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_schemas_properties_are_classified_through_references_and_nullable_forms() {
        let schema = json!({
            "properties": {
                "count": {"type": "integer"},
                "angle": {"type": ["number", "null"]},
                "name": {"type": ["string", "null"]},
                "flag": {"type": "boolean"},
                "status": {"$ref": "#/$defs/Status"},
                "fit": {"anyOf": [{"$ref": "#/$defs/Fit"}, {"type": "null"}]},
                "list": {"type": "array", "items": {"type": "number"}},
                "map": {"type": "object", "additionalProperties": {"type": "number"}},
                "either": {"anyOf": [{"type": "number"}, {"type": "string"}]},
            },
            "$defs": {
                "Status": {"type": "string", "enum": ["settled", "unstable"]},
                "Fit": {"type": "object", "properties": {"a": {"type": "number"}}},
            }
        });
        let kinds: Vec<(String, ColumnKind)> = columns_from_schema(&schema)
            .unwrap()
            .into_iter()
            .map(|c| (c.name, c.kind))
            .collect();
        let kind = |n: &str| kinds.iter().find(|(k, _)| k == n).map(|(_, k)| *k);
        assert_eq!(kind("count"), Some(ColumnKind::Number));
        assert_eq!(kind("angle"), Some(ColumnKind::Number));
        assert_eq!(kind("name"), Some(ColumnKind::Text));
        assert_eq!(kind("flag"), Some(ColumnKind::Bool));
        assert_eq!(kind("status"), Some(ColumnKind::Text));
        assert_eq!(kind("fit"), Some(ColumnKind::Json));
        assert_eq!(kind("list"), Some(ColumnKind::Json));
        assert_eq!(kind("map"), Some(ColumnKind::Json));
        assert_eq!(kind("either"), Some(ColumnKind::Json));
        assert!(columns_from_schema(&json!({"type": "object"})).is_err());
    }

    #[test]
    fn the_kept_list_has_the_run_results_columns() {
        let numeric = numeric_columns();
        assert!(numeric.contains(&"n_side") && numeric.contains(&"wall_s_total"));
        assert!(!numeric.contains(&"status") && !numeric.contains(&"heap_formed"));
        assert!(json_columns().contains(&"diagnostics"));
        assert_eq!(
            scalar_columns().len() + json_columns().len(),
            result_columns().len()
        );
    }
}
