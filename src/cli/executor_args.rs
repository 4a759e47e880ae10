//! Flags that choose where the jobs run (`submit`, `resume`): the local pool or Slurm.

use super::db_args::WorkerArgs;
use crate::campaign::Executor;
use crate::campaign::slurm::SlurmOptions;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ExecutorKind {
    /// Worker threads in this process (the default).
    #[default]
    Local,
    /// One Slurm job array per campaign; `collect`, `status` and `report` bring the results in.
    Slurm,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ExecutorArgs {
    /// Where the jobs run.
    #[arg(long, value_enum, default_value = "local")]
    pub executor: ExecutorKind,
    #[command(flatten)]
    pub workers: WorkerArgs,
    /// Slurm: the partition (sbatch --partition).
    #[arg(long, help_heading = "Slurm executor")]
    pub partition: Option<String>,
    /// Slurm: the time limit of each array task, HH:MM:SS (sbatch --time).
    #[arg(long, help_heading = "Slurm executor")]
    pub time: Option<String>,
    /// Slurm: CPUs per array task (sbatch --cpus-per-task; default 1).
    #[arg(long, help_heading = "Slurm executor")]
    pub cpus_per_task: Option<u32>,
    /// Slurm: jobs each array task runs one after the other (raised to fit MaxArraySize).
    #[arg(long, default_value_t = 1, help_heading = "Slurm executor")]
    pub jobs_per_task: usize,
    /// Slurm: one more #SBATCH line for the script, e.g. --sbatch-arg=--mem=4G (repeatable).
    #[arg(long, allow_hyphen_values = true, help_heading = "Slurm executor")]
    pub sbatch_arg: Vec<String>,
    /// Slurm: seconds before the time limit at which a task is told to stop (SIGUSR1): the
    /// running job writes its checkpoint and the task exits; `resume --executor slurm` goes on.
    #[arg(long, default_value_t = 180, help_heading = "Slurm executor")]
    pub signal_before: u32,
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// How often a running job writes its checkpoint.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckpointArgs {
    /// Wall time between two checkpoints of a running job, s (0: none, except when the job
    /// is stopped on purpose). It changes no job's key or result.
    #[arg(long, default_value_t = crate::run::checkpoint::DEFAULT_INTERVAL_S, value_name = "SECONDS")]
    pub checkpoint_interval: f64,
}

impl CheckpointArgs {
    pub fn interval_s(&self) -> anyhow::Result<f64> {
        let s = self.checkpoint_interval;
        if !s.is_finite() || s < 0.0 {
            anyhow::bail!("--checkpoint-interval must be 0 (off) or a number of seconds, got {s}");
        }
        Ok(s)
    }
}

impl ExecutorArgs {
    pub fn executor(&self) -> anyhow::Result<Executor> {
        match self.executor {
            ExecutorKind::Local => {
                let slurm_flags = self.partition.is_some()
                    || self.time.is_some()
                    || self.cpus_per_task.is_some()
                    || self.jobs_per_task != 1
                    || !self.sbatch_arg.is_empty();
                if slurm_flags {
                    anyhow::bail!(
                        "--partition, --time, --cpus-per-task, --jobs-per-task and --sbatch-arg are for the Slurm executor: add --executor slurm"
                    );
                }
                Ok(Executor::Local {
                    workers: self.workers.count(),
                    checkpoint_interval_s: self.checkpoint.interval_s()?,
                })
            }
            ExecutorKind::Slurm => {
                if self.workers.workers.is_some() {
                    anyhow::bail!(
                        "--workers is for the local executor; with Slurm, each array task runs its jobs one at a time (see --jobs-per-task)"
                    );
                }
                if self.jobs_per_task == 0 {
                    anyhow::bail!("--jobs-per-task must be at least 1");
                }
                Ok(Executor::Slurm(SlurmOptions {
                    partition: self.partition.clone(),
                    time: self.time.clone(),
                    cpus_per_task: self.cpus_per_task,
                    jobs_per_task: self.jobs_per_task,
                    sbatch_args: self.sbatch_arg.clone(),
                    binary: std::env::current_exe()
                        .map_err(|e| anyhow::anyhow!("cannot find this program's path: {e}"))?,
                    checkpoint_interval_s: self.checkpoint.interval_s()?,
                    signal_before_s: self.signal_before,
                }))
            }
        }
    }
}
