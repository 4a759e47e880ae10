//! A campaign file's error: the file, the JSON path inside it, and what was expected.

use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CampaignError {
    /// The campaign file as the user named it.
    pub file: String,
    /// Where in the file, e.g. `vary[0].values[3]` (empty for the file as a whole).
    pub path: String,
    pub message: String,
}

impl fmt::Display for CampaignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.path, self.message)
        }
    }
}

impl std::error::Error for CampaignError {}

/// The file's name as the user gave it and its text; an error says which `kind` of file
/// (campaign, calibration) could not be read.
pub fn read_file(path: &std::path::Path, kind: &str) -> Result<(String, String), CampaignError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CampaignError {
        file: file.clone(),
        path: String::new(),
        message: format!("cannot read the {kind} file: {e}"),
    })?;
    Ok((file, text))
}
