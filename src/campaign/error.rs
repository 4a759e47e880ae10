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
