//! Every shipped series settles: one seed of a set of campaign groups generated at full
//! size, checked against what each group is built to do (docs/physics.md#every-series-settles).
//! The covering set (`groups::covering_set`) holds every campaign file and every distinct
//! deposition of them at least once; `groups::every_group` is the longer check before a
//! release.

pub mod groups;
pub mod outcome;

pub use groups::{Expect, MAX_GRAINS, SmokeGroup, covering_set, every_group};
pub use outcome::{Ending, Outcome, run_groups};

/// The campaign files of a folder (`*.json`), in name order.
pub fn campaign_files(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("no campaign files in {}", dir.display()));
    }
    Ok(files)
}
