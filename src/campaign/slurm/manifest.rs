//! A submission's task list, `submit-<n>.tasks.json`: which job keys each array task runs,
//! and where the job files, the result files and the sample cache are.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "aor-campaign-tasks/1";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub campaign: String,
    pub submission: u32,
    pub jobs_dir: PathBuf,
    pub results_dir: PathBuf,
    pub collected_dir: PathBuf,
    pub cache_dir: PathBuf,
    /// Job keys by task index.
    pub tasks: Vec<Vec<String>>,
}

impl Manifest {
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the task list: {e}", path.display()))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a task list: {e}", path.display()))?;
        if m.format != FORMAT {
            return Err(format!(
                "{}: format {:?}, expected {FORMAT:?}",
                path.display(),
                m.format
            ));
        }
        Ok(m)
    }

    /// The campaign's work folder: the one that holds the results folder.
    pub fn work_dir(&self) -> crate::campaign::work_dir::WorkDir {
        crate::campaign::work_dir::WorkDir {
            root: self
                .results_dir
                .parent()
                .unwrap_or(Path::new("."))
                .to_path_buf(),
        }
    }

    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(
            path,
            serde_json::to_string_pretty(self).expect("plain data") + "\n",
        )
    }
}

/// Splits `keys` (in order) into tasks of `per_task` keys (at least 1), more per task when
/// that would make more than `max_tasks` tasks. Returns the tasks and the keys per task.
pub fn pack(keys: &[String], per_task: usize, max_tasks: usize) -> (Vec<Vec<String>>, usize) {
    let max_tasks = max_tasks.max(1);
    let mut per_task = per_task.max(1);
    if keys.len().div_ceil(per_task) > max_tasks {
        per_task = keys.len().div_ceil(max_tasks);
    }
    (
        keys.chunks(per_task).map(<[String]>::to_vec).collect(),
        per_task,
    )
}

#[cfg(test)]
mod tests {
    use super::pack;

    fn keys(n: usize) -> Vec<String> {
        (0..n).map(|i| i.to_string()).collect()
    }

    #[test]
    fn packs_in_order_and_respects_the_array_limit() {
        let (tasks, k) = pack(&keys(5), 2, 1001);
        assert_eq!(k, 2);
        assert_eq!(tasks, [vec!["0", "1"], vec!["2", "3"], vec!["4"]]);
        // 2,500 jobs one per task would be 2,500 tasks: packed 3 per task, 834 tasks.
        let (tasks, k) = pack(&keys(2500), 1, 1001);
        assert_eq!((k, tasks.len()), (3, 834));
        assert_eq!(tasks.iter().map(Vec::len).sum::<usize>(), 2500);
        let (tasks, k) = pack(&keys(1001), 1, 1001);
        assert_eq!((k, tasks.len()), (1, 1001));
        let (tasks, _) = pack(&keys(3), 0, 0);
        assert_eq!(tasks.len(), 1);
    }
}
