//! The result file: one finished job, self-contained, as a cluster worker leaves it for
//! the coordinator. JSON:
//!
//! ```json
//! { "format": "aor-campaign-result/1", "campaign": "tiny", "key": "<sha-256 of the job>",
//!   "status": "done", "result": { ...as `simulate --json` prints it... }, "error": null,
//!   "started_at": 1.7e9, "finished_at": 1.7e9, "host": "node12",
//!   "slurm_array_id": "41", "slurm_task": 3 }
//! ```
//!
//! `status` is `done` (with `result`), `failed` (with `error`: no result could be
//! produced) or `interrupted` (with `error`: stopped with a checkpoint to go on from). The file is written to a hidden temporary name in the same folder and then
//! renamed to `<key>.json`, so a reader sees the whole file or none.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "aor-campaign-result/1";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FileStatus {
    Done,
    Failed,
    /// Stopped with a checkpoint (Slurm's warning before the time limit): `error` says
    /// where; the job goes on from its checkpoint when it is submitted again.
    Interrupted,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultFile {
    pub format: String,
    pub campaign: String,
    pub key: String,
    pub status: FileStatus,
    pub result: Option<Value>,
    pub error: Option<String>,
    pub started_at: f64,
    pub finished_at: f64,
    pub host: String,
    pub slurm_array_id: Option<String>,
    pub slurm_task: Option<u32>,
}

impl ResultFile {
    /// The outcome: the result's JSON, or the error.
    pub fn outcome(&self) -> Result<&Value, &str> {
        match (&self.status, &self.result, &self.error) {
            (FileStatus::Done, Some(r), _) => Ok(r),
            (_, _, Some(e)) => Err(e),
            _ => Err("no error given"),
        }
    }

    /// Whether the content is whole and consistent; the reason when not.
    pub fn check(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!("format {:?}, expected {FORMAT:?}", self.format));
        }
        if self.key.len() != 64 || !self.key.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(format!("the job key {:?} is not a SHA-256", self.key));
        }
        match (self.status, &self.result, &self.error) {
            (FileStatus::Done, Some(Value::Object(r)), _) => {
                let status = r.get("status").and_then(Value::as_str);
                if !matches!(status, Some("settled" | "not_settled" | "unstable")) {
                    return Err(format!("the result's status is {status:?}"));
                }
                Ok(())
            }
            (FileStatus::Done, _, _) => Err("status done without a result object".into()),
            (FileStatus::Failed | FileStatus::Interrupted, _, Some(_)) => Ok(()),
            (FileStatus::Failed, _, None) => Err("status failed without an error".into()),
            (FileStatus::Interrupted, _, None) => Err("status interrupted without a reason".into()),
        }
    }
}

/// Reads and checks a result file.
pub fn read(path: &Path) -> Result<ResultFile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read it: {e}"))?;
    let file: ResultFile =
        serde_json::from_str(&text).map_err(|e| format!("not a result file: {e}"))?;
    file.check()?;
    Ok(file)
}

/// `<key>.json` in `dir`.
pub fn path_for(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("{key}.json"))
}

/// A finished result file's name (temporary ones start with a dot).
pub fn is_result_name(name: &str) -> bool {
    name.ends_with(".json") && !name.starts_with('.')
}

/// Writes `file` into `dir` as `<key>.json`: a temporary name first, synced, then renamed.
pub fn write(dir: &Path, file: &ResultFile) -> std::io::Result<PathBuf> {
    let target = path_for(dir, &file.key);
    let tmp = dir.join(format!(
        ".{}.json.tmp-{}-{}",
        file.key,
        file.host,
        std::process::id()
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(
            serde_json::to_string_pretty(file)
                .expect("plain data")
                .as_bytes(),
        )?;
        f.write_all(b"\n")?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, &target)?;
    Ok(target)
}

/// This machine's short host name.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().split('.').next().unwrap_or_default().to_string())
        .unwrap_or_else(|_| "unknown-host".into())
}
