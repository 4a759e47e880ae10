//! The Slurm executor: a campaign's outstanding jobs handed to Slurm as one job array
//! whose task `i` runs `aor-campaign worker --task i` on its share (`manifest`), the
//! readable sbatch script (`script`), what Slurm has queued (`queue`), the submission
//! (`submit`) and what a task does on its node (`task`). Workers never open the database:
//! each finished job is a result file, and the coordinator collects them.

pub mod manifest;
pub mod queue;
pub mod script;
pub mod submit;
pub mod task;

pub use manifest::{Manifest, pack};
pub use queue::{Queue, TaskState};
pub use submit::{Dispatch, Submitted, dispatch};
pub use task::{TaskSummary, run_task};

use std::path::PathBuf;

/// How to submit: the sbatch options and the packing of jobs into tasks.
#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    /// `--time` of each task (HH:MM:SS, or any form sbatch takes).
    pub time: Option<String>,
    pub cpus_per_task: Option<u32>,
    /// Jobs run one after the other by each task (at least 1; raised when the array would
    /// exceed Slurm's `MaxArraySize`).
    pub jobs_per_task: usize,
    /// More `#SBATCH` lines, as given (e.g. `--account=abc`, `--mem=4G`).
    pub sbatch_args: Vec<String>,
    /// The `aor-campaign` binary the tasks run (on a file system the nodes see).
    pub binary: PathBuf,
    /// Wall time between two checkpoints of a running job, s.
    pub checkpoint_interval_s: f64,
    /// Seconds before the time limit at which Slurm sends the task SIGUSR1
    /// (`--signal=B:USR1@<s>`): the running job checkpoints and the task exits.
    pub signal_before_s: u32,
}
