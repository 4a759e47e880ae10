//! A campaign's work folder, `<database folder>/<campaign>.work/`, shared by the
//! coordinator and the cluster workers (it must be on a file system both see):
//!
//! * `jobs/<key>.json`: each job's filled JSON, as the workers read it;
//! * `submit-<n>.sbatch`, `submit-<n>.tasks.json`: the n-th submission's script and its
//!   task list (which job keys each array task runs);
//! * `logs/`: the tasks' Slurm output;
//! * `checkpoints/<key>.ckpt`: running jobs' checkpoints, local pool and Slurm alike
//!   (`set-aside/` keeps unusable ones with a `.why` file); `progress/<key>.json`: the
//!   progress records of cluster jobs;
//! * `results/<key>.json`: result files, each written to a hidden temporary name and then
//!   renamed; `collect` moves them on to `collected/`, `skipped/` (unknown or already
//!   recorded job) or `quarantine/` (unreadable, with a `.why` file beside).

use std::path::{Path, PathBuf};

pub use crate::codec::move_into;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorkDir {
    pub root: PathBuf,
}

impl WorkDir {
    /// `<database folder>/<campaign>.work/`, absolute (the workers run elsewhere).
    pub fn for_campaign(db: &Path, campaign: &str) -> Self {
        let folder = db
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let folder = std::path::absolute(folder).unwrap_or_else(|_| folder.to_path_buf());
        Self {
            root: folder.join(format!("{campaign}.work")),
        }
    }

    pub fn jobs(&self) -> PathBuf {
        self.root.join("jobs")
    }
    pub fn job_file(&self, key: &str) -> PathBuf {
        self.jobs().join(format!("{key}.json"))
    }
    pub fn logs(&self) -> PathBuf {
        self.root.join("logs")
    }
    pub fn results(&self) -> PathBuf {
        self.root.join("results")
    }
    pub fn collected(&self) -> PathBuf {
        self.root.join("collected")
    }
    pub fn skipped(&self) -> PathBuf {
        self.root.join("skipped")
    }
    pub fn quarantine(&self) -> PathBuf {
        self.root.join("quarantine")
    }
    /// Running jobs' checkpoints, `<key>.ckpt` (deleted once the result is stored).
    pub fn checkpoints(&self) -> PathBuf {
        self.root.join("checkpoints")
    }
    /// Cluster jobs' progress records, `<key>.json`.
    pub fn progress(&self) -> PathBuf {
        self.root.join("progress")
    }
    pub fn script(&self, n: u32) -> PathBuf {
        self.root.join(format!("submit-{n}.sbatch"))
    }
    pub fn manifest(&self, n: u32) -> PathBuf {
        self.root.join(format!("submit-{n}.tasks.json"))
    }

    /// Creates the folders.
    pub fn create(&self) -> std::io::Result<()> {
        for d in [
            self.jobs(),
            self.logs(),
            self.results(),
            self.checkpoints(),
            self.progress(),
        ] {
            std::fs::create_dir_all(d)?;
        }
        Ok(())
    }

    /// The number of the next submission (1 for the first).
    pub fn next_submission(&self) -> u32 {
        (1..)
            .find(|&n| !self.script(n).exists())
            .expect("a free number")
    }
}
