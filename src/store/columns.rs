//! The results table's columns: each scalar field of a run result (by its JSON name) has
//! its own column, the structured ones are JSON text, and the whole result is kept too.

use rusqlite::Transaction;
use rusqlite::types::Value as Sql;
use serde_json::Value;

/// The scalar fields of `RunResult` (measurements flattened), in the migration's order.
pub const SCALAR_COLUMNS: &[&str] = &[
    "status",
    "device",
    "n_part",
    "seed",
    "dt",
    "dt_fraction",
    "t_ref_s",
    "rho",
    "wall_speed_m_s",
    "steps_generation",
    "steps_collapse",
    "sim_time_generation_s",
    "sim_time_s",
    "wall_s_generation",
    "wall_s_collapse",
    "wall_s_measure",
    "steps_per_s",
    "cundall_number",
    "initial_particles",
    "lost_particles",
    "remaining_particles",
    "heap_formed",
    "sample_from_cache",
    "sample_file",
    "aor_deg",
    "aor_std_deg",
    "aor_jgs_deg",
    "surface_points",
    "void_ratio_initial",
    "void_ratio_initial_reference",
    "void_ratio_initial_tet",
    "void_ratio_final",
    "void_ratio_final_tet",
    "coordination_initial",
    "coordination_initial_pairs",
    "coordination_initial_no_rattlers",
    "coordination_final",
    "coordination_final_pairs",
    "coordination_final_no_rattlers",
    "rattlers_final",
    "mean_stress_pa",
    "phi_mob_deg",
    "rebuilds_collapse",
    "n_side",
];

/// Structured fields, stored as JSON text in a column of the same name.
pub const JSON_COLUMNS: &[&str] = &[
    "aor_linear",
    "aor_quad",
    "aor_window",
    "aor_scan",
    "stress_tensor_pa",
    "principal_stresses_pa",
    "wall_time_s",
    "diagnostics",
    "notes",
    "warnings",
    "errors",
    "stage_s_collapse",
    "sleep",
    "resumed_from_steps",
    "checkpoints_set_aside",
    "aor_profile",
];

/// Numeric columns a report can average: the scalar ones that are numbers, and
/// `wall_s_total` (a generated column: the three phases' wall times).
pub fn numeric_columns() -> Vec<&'static str> {
    let text = [
        "status",
        "device",
        "sample_file",
        "heap_formed",
        "sample_from_cache",
    ];
    SCALAR_COLUMNS
        .iter()
        .copied()
        .filter(|c| !text.contains(c))
        .chain(["wall_s_total"])
        .collect()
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
    for &c in SCALAR_COLUMNS {
        names.push(c);
        values.push(to_sql(json.get(c).unwrap_or(&Value::Null)));
    }
    for &c in JSON_COLUMNS {
        names.push(c);
        values.push(Sql::Text(json.get(c).unwrap_or(&Value::Null).to_string()));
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
