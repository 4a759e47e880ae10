//! Reading a saved state to re-measure.

use super::snapshot::Snapshot;
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ReadStateError {
    #[error("cannot read the state file {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a JSON snapshot")]
    Parse {
        path: PathBuf,
        source: serde_json::Error,
    },
}

/// Reads a state file. For now a JSON-serialised [`Snapshot`]; the binary sample format will
/// be recognised here too.
pub fn read_state(path: &Path) -> Result<Snapshot, ReadStateError> {
    let text = std::fs::read_to_string(path).map_err(|source| ReadStateError::Io {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| ReadStateError::Parse {
        path: path.to_owned(),
        source,
    })
}
