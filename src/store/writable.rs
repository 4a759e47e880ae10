//! Whether the database can be written where it is, asked before SQLite is: SQLite opens
//! a file it cannot write read-only and later says only "attempt to write a readonly
//! database", without the reason (the folder's or the file's permissions).

use super::{Result, StoreError};
use std::path::Path;

/// The database file and its folder (where SQLite keeps its `-wal` and `-shm` files) can be
/// written; otherwise the refusal names which, with the operating system's reason.
pub fn check(path: &Path) -> Result<()> {
    let refused = |what: String, e: std::io::Error| StoreError::Refused {
        path: path.display().to_string(),
        message: format!("{what}: {e}"),
    };
    if path.exists() {
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| refused("cannot be opened for writing".into(), e))?;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let probe = dir.join(format!(".aor-write-check-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| refused(format!("its folder {} cannot be written", dir.display()), e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
