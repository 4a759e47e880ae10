//! Whether a file is this program's database, asked before anything changes it (the
//! journal mode, the schema): another program's SQLite file is refused as it is.

use super::{Result, StoreError};
use rusqlite::Connection;
use std::path::Path;

/// The tables every database of this program has, from its first schema on.
const OURS: [&str; 3] = ["campaigns", "jobs", "results"];

/// `Ok` for an empty (new) database or one of this program's at schema version `latest`
/// or older; a refusal that says what was expected otherwise.
pub fn check(conn: &Connection, path: &Path, latest: usize) -> Result<()> {
    let sql = super::sql_error(path);
    let version = conn
        .pragma_query_value(None, "user_version", |r| r.get::<_, i64>(0))
        .map_err(&sql)?;
    let mut stmt = conn
        .prepare(
            "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name",
        )
        .map_err(&sql)?;
    let tables = stmt
        .query_map([], |r| r.get::<_, String>(0))
        .map_err(&sql)?
        .collect::<rusqlite::Result<Vec<String>>>()
        .map_err(&sql)?;
    let refused = |message: String| {
        Err(StoreError::Refused {
            path: path.display().to_string(),
            message,
        })
    };
    if tables.is_empty() && version == 0 {
        return Ok(());
    }
    let missing: Vec<&str> = OURS
        .iter()
        .copied()
        .filter(|t| !tables.iter().any(|have| have == t))
        .collect();
    if version == 0 || !missing.is_empty() {
        return refused(format!(
            "not an aor-campaign database (another program's SQLite file?): expected the tables {} and a schema version from 1 to {latest}, found {} and schema version {version}{}; it was left as it is: name another file with --db",
            OURS.join(", "),
            listed(&tables),
            if missing.is_empty() {
                String::new()
            } else {
                format!(" (no table {})", missing.join(", "))
            }
        ));
    }
    if version as usize > latest {
        return refused(format!(
            "schema version {version} is newer than this program's ({latest}): it was written by a newer aor-campaign; use that one"
        ));
    }
    Ok(())
}

/// At most six table names, then how many more.
fn listed(tables: &[String]) -> String {
    match tables.len() {
        0 => "no table".into(),
        n if n <= 6 => format!("the table(s) {}", tables.join(", ")),
        n => format!("the tables {} and {} more", tables[..6].join(", "), n - 6),
    }
}
