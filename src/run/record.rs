//! A running job's progress record: where it stands (phase, steps, simulated time against
//! the expected end), its last checkpoint and its resumes. The local pool keeps it in the
//! job's row with the heartbeat; a cluster task writes it beside its result files
//! (`<campaign>.work/progress/<key>.json`). `status` and any later tool read the same.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordState {
    Running,
    /// Stopped on purpose with a checkpoint; it goes on from there when started again.
    Interrupted,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProgressRecord {
    pub state: RecordState,
    /// `generation` or `collapse`.
    pub phase: String,
    /// Steps of the run so far, generation and collapse together.
    pub run_steps: u64,
    /// Simulated time of the phase, s, and the earliest it can end, when known.
    pub sim_time_s: f64,
    pub expected_end_s: Option<f64>,
    pub grains: usize,
    pub lost: usize,
    /// Unix time and run step of the last checkpoint.
    pub checkpoint_at: Option<f64>,
    pub checkpoint_steps: Option<u64>,
    pub resumed_from_steps: Vec<u64>,
    /// Unix time of this record.
    pub updated_at: f64,
}

impl ProgressRecord {
    /// Share of the phase's expected simulated time done, capped at 99 % (the phase may
    /// go on past its earliest end).
    pub fn percent(&self) -> Option<f64> {
        let end = self.expected_end_s.filter(|e| *e > 0.0)?;
        Some((100.0 * self.sim_time_s / end).min(99.0))
    }

    /// Seconds since the last checkpoint, at `now`.
    pub fn checkpoint_age_s(&self, now: f64) -> Option<f64> {
        self.checkpoint_at.map(|t| (now - t).max(0.0))
    }

    /// One line for `status`.
    pub fn line(&self, now: f64) -> String {
        let mut s = format!(
            "{} {}, step {}, t {:.3} s",
            match self.state {
                RecordState::Running => "running",
                RecordState::Interrupted => "interrupted in",
            },
            self.phase,
            self.run_steps,
            self.sim_time_s
        );
        if let (Some(end), Some(p)) = (self.expected_end_s, self.percent()) {
            s += &format!(" of {end:.3} s expected ({p:.0} %)");
        }
        match self.checkpoint_age_s(now) {
            Some(age) => s += &format!(", checkpoint {age:.0} s old"),
            None => s += ", no checkpoint yet",
        }
        if !self.resumed_from_steps.is_empty() {
            s += &format!(", resumed {} time(s)", self.resumed_from_steps.len());
        }
        s
    }
}

/// Where a run leaves its record.
#[derive(Clone, Debug)]
pub enum ProgressSink {
    /// Read by the pool's coordinator, which writes it with the heartbeat.
    Shared(Arc<Mutex<Option<ProgressRecord>>>),
    /// A file, rewritten atomically at most every few seconds.
    File(PathBuf),
}

/// Least wall time between two writes of a record file.
const FILE_PERIOD: Duration = Duration::from_secs(5);

/// Hands records to a sink.
pub struct Recorder {
    sink: ProgressSink,
    last_file_write: Option<Instant>,
}

impl Recorder {
    pub fn new(sink: ProgressSink) -> Self {
        Self {
            sink,
            last_file_write: None,
        }
    }

    /// Passes `record` on (`force`: write a file even if one was written just now).
    pub fn put(&mut self, record: ProgressRecord, force: bool) {
        match &self.sink {
            ProgressSink::Shared(slot) => {
                *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(record);
            }
            ProgressSink::File(path) => {
                if !force
                    && self
                        .last_file_write
                        .is_some_and(|t| t.elapsed() < FILE_PERIOD)
                {
                    return;
                }
                let text = serde_json::to_string_pretty(&record).expect("plain data");
                if let Err(e) = crate::codec::write_atomically(path, text.as_bytes()) {
                    tracing::warn!("cannot write the progress record {}: {e}", path.display());
                }
                self.last_file_write = Some(Instant::now());
            }
        }
    }
}

/// Reads a record file (`None` when absent or unreadable).
pub fn read(path: &std::path::Path) -> Option<ProgressRecord> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}
