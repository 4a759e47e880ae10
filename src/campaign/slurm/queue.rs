//! What Slurm has queued, from `squeue` (no accounting, so no `sacct`): the state of each
//! array task still in the queue.

use crate::store::Store;
use std::collections::HashMap;
use std::process::Command;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskState {
    /// Waiting to start (PENDING, or held, or requeued).
    Queued,
    /// Started (RUNNING, CONFIGURING, COMPLETING, ...).
    Running,
}

/// The array tasks in the queue, by (array job id, task index).
#[derive(Clone, Debug, Default)]
pub struct Queue {
    pub tasks: HashMap<(String, u32), TaskState>,
}

impl Queue {
    /// Asks `squeue` (every job, one line per array task).
    pub fn ask() -> Result<Self, String> {
        let out = Command::new("squeue")
            .args(["-h", "-r", "-o", "%F|%K|%T"])
            .output()
            .map_err(|e| format!("cannot run squeue: {e} (is Slurm's client installed?)"))?;
        if !out.status.success() {
            return Err(format!(
                "squeue failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(Self::parse(&String::from_utf8_lossy(&out.stdout)))
    }

    /// Reads `squeue -h -r -o '%F|%K|%T'` output; jobs that are not array tasks are left out.
    pub fn parse(text: &str) -> Self {
        let mut tasks = HashMap::new();
        for line in text.lines() {
            let mut parts = line.trim().split('|');
            let (Some(array), Some(task), Some(state)) = (parts.next(), parts.next(), parts.next())
            else {
                continue;
            };
            let Ok(task) = task.parse::<u32>() else {
                continue;
            };
            let state = match state {
                "PENDING" | "REQUEUED" | "REQUEUE_HOLD" | "REQUEUE_FED" | "SUSPENDED" => {
                    TaskState::Queued
                }
                "COMPLETED" | "CANCELLED" | "FAILED" | "TIMEOUT" | "NODE_FAIL" | "PREEMPTED"
                | "BOOT_FAIL" | "DEADLINE" | "OUT_OF_MEMORY" => continue,
                _ => TaskState::Running,
            };
            tasks.insert((array.to_string(), task), state);
        }
        Self { tasks }
    }

    pub fn get(&self, array: &str, task: u32) -> Option<TaskState> {
        self.tasks.get(&(array.to_string(), task)).copied()
    }

    /// Whether any task of `array` is still in the queue.
    pub fn has_array(&self, array: &str) -> bool {
        self.tasks.keys().any(|(a, _)| a == array)
    }
}

#[cfg(test)]
mod tests {
    use super::{Queue, TaskState};

    #[test]
    fn reads_array_tasks_and_leaves_out_the_rest() {
        let q = Queue::parse(
            "41|0|RUNNING\n41|1|PENDING\n41|2|COMPLETING\n41|3|CANCELLED\n50|N/A|RUNNING\nbad line\n",
        );
        assert_eq!(q.get("41", 0), Some(TaskState::Running));
        assert_eq!(q.get("41", 1), Some(TaskState::Queued));
        assert_eq!(q.get("41", 2), Some(TaskState::Running));
        assert_eq!(q.get("41", 3), None);
        assert_eq!(q.tasks.len(), 3);
        assert!(q.has_array("41") && !q.has_array("50"));
    }
}

/// The jobs without an outcome of a campaign handed to Slurm, by what `squeue` says of
/// their task.
#[derive(serde::Serialize)]
pub struct SlurmStatus {
    /// Array job ids, oldest first.
    pub arrays: Vec<String>,
    pub queued: usize,
    pub running: usize,
    /// Neither queued nor running nor with a result (e.g. cancelled): `resume --executor
    /// slurm` submits them again.
    pub not_in_queue: usize,
    /// Why the queue could not be read (then the three counts are 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub queue_error: Option<String>,
}

/// `None` for a campaign never handed to Slurm; asks `squeue` once, on the first one that was.
pub fn slurm_status(
    store: &Store,
    campaign: &str,
    queue: &mut Option<Result<Queue, String>>,
) -> anyhow::Result<Option<SlurmStatus>> {
    let arrays = store.slurm_arrays(campaign)?;
    if arrays.is_empty() {
        return Ok(None);
    }
    let mut out = SlurmStatus {
        arrays: arrays.into_iter().map(|a| a.array_id).collect(),
        queued: 0,
        running: 0,
        not_in_queue: 0,
        queue_error: None,
    };
    match queue.get_or_insert_with(Queue::ask) {
        Err(e) => out.queue_error = Some(e.clone()),
        Ok(q) => {
            for job in store.outstanding(campaign)? {
                let state = match (&job.slurm_array_id, job.slurm_task) {
                    (Some(a), Some(t)) => q.get(a, t),
                    _ => None,
                };
                match state {
                    Some(TaskState::Queued) => out.queued += 1,
                    Some(TaskState::Running) => out.running += 1,
                    None => out.not_in_queue += 1,
                }
            }
        }
    }
    Ok(Some(out))
}
