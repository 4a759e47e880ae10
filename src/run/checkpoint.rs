//! A run's checkpoints: everything a job needs to go on bit for bit after a kill, a reboot
//! or a cluster's time limit — the world (either shape model, with its list, renumbering
//! and sleep state), the phase and its loop's state (the stopping rules' peaks, the wall's
//! schedule, the lost grains), the result so far (the generation's report, the timers),
//! the settled sample's measurements, the VTK frame counter.
//!
//! One file per job, `<dir>/<job key>.ckpt`, written every `interval_s` of wall time at a
//! check of the phase (a temporary name, fsync, rename: a reader sees the last whole file
//! or none) and deleted by the caller once the result is stored. Layout: magic and format
//! version, the run's state as JSON, the world's bytes (`World::save_state`), and the
//! SHA-256 of all before it. A file that cannot be read, fails its hash, or belongs to
//! another job, format or program version is moved to `<dir>/set-aside/` with a `.why`
//! file beside it, and the job starts over: never a wrong result.

use super::RunResult;
use crate::codec::{Reader, Writer, write_atomically};
use crate::measure::Measurements;
use crate::scene::CollapseState;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

const MAGIC: &[u8; 8] = b"AORCKPT\0";
/// Bump when the layout or the run state's meaning changes.
pub const FORMAT_VERSION: u32 = 1;
/// The default wall time between two checkpoints, s.
pub const DEFAULT_INTERVAL_S: f64 = 300.0;

/// A flag set from outside the run (a signal handler, the pool's coordinator): the run
/// writes a checkpoint at its next check and stops.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// How a run keeps checkpoints; none of it changes the result.
#[derive(Clone, Debug)]
pub struct Checkpointing {
    /// The folder of the checkpoint files (`<campaign>.work/checkpoints/`).
    pub dir: PathBuf,
    /// The job's key (SHA-256 of its canonical JSON): the file's name and its identity.
    pub job_key: String,
    /// Wall time between two checkpoints, s; 0 writes none unless the run is stopped (a
    /// checkpoint found is used all the same).
    pub interval_s: f64,
    pub stop: StopFlag,
}

impl Checkpointing {
    pub fn path(&self) -> PathBuf {
        path_for(&self.dir, &self.job_key)
    }
}

/// `<dir>/<key>.ckpt`.
pub fn path_for(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("{key}.ckpt"))
}

/// Where the phase stood, with what only that phase needs.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "phase", rename_all = "snake_case")]
pub enum Stage {
    Generation {
        #[serde(with = "crate::codec::f64_bits")]
        peak: f64,
    },
    Collapse {
        state: Box<CollapseState>,
        /// The settled sample's measurements.
        initial: Box<Measurements>,
        /// The kernel's stage times of the collapse's earlier attempts, s.
        stage_s: Vec<(String, f64)>,
    },
}

/// The run's state in a checkpoint (the world apart).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    /// The result as it stood: the generation's report, the timers so far, the resumes.
    pub result: RunResult,
    pub stage: Stage,
    /// The VTK frames written so far and the simulated time of the next one.
    pub vtk: Option<(usize, f64)>,
}

#[derive(Serialize, Deserialize)]
struct Meta {
    job_key: String,
    program: String,
    world_format: u32,
    written_at: f64,
    /// Steps of the run (generation and collapse together) at the checkpoint.
    run_steps: u64,
    state: RunState,
}

/// A checkpoint as read back.
#[derive(Debug)]
pub struct Saved {
    pub state: RunState,
    pub world: Vec<u8>,
    pub run_steps: u64,
}

fn program() -> String {
    format!("aor-campaign {}", env!("CARGO_PKG_VERSION"))
}

fn encode(job_key: &str, run_steps: u64, state: &RunState, world: &[u8]) -> Vec<u8> {
    let meta = Meta {
        job_key: job_key.to_string(),
        program: program(),
        world_format: crate::dem::world::STATE_VERSION,
        written_at: crate::store::now(),
        run_steps,
        state: state.clone(),
    };
    let mut w = Writer::default();
    w.header(MAGIC, FORMAT_VERSION);
    w.blob(serde_json::to_string(&meta).expect("plain data").as_bytes());
    w.blob(world);
    let hash = Sha256::digest(&w.bytes);
    w.bytes.extend_from_slice(&hash);
    w.bytes
}

fn decode(bytes: &[u8], job_key: &str) -> Result<Saved, String> {
    if bytes.len() < 32 {
        return Err(format!("truncated: {} bytes", bytes.len()));
    }
    let (body, hash) = bytes.split_at(bytes.len() - 32);
    let mut r = Reader::new(body);
    r.header(MAGIC, FORMAT_VERSION, "a checkpoint")?;
    if Sha256::digest(body).as_slice() != hash {
        return Err("its checksum does not match: the file is truncated or corrupt".into());
    }
    let meta: Meta = serde_json::from_slice(r.blob()?)
        .map_err(|e| format!("its run state cannot be read: {e}"))?;
    let world = r.blob()?.to_vec();
    r.finish("the checkpoint")?;
    if meta.job_key != job_key {
        return Err(format!("it is of another job ({})", meta.job_key));
    }
    if meta.program != program() {
        return Err(format!(
            "it was written by {}, this is {}",
            meta.program,
            program()
        ));
    }
    if meta.world_format != crate::dem::world::STATE_VERSION {
        return Err(format!(
            "its world is in format {}, this program reads {}",
            meta.world_format,
            crate::dem::world::STATE_VERSION
        ));
    }
    Ok(Saved {
        state: meta.state,
        world,
        run_steps: meta.run_steps,
    })
}

/// The job's checkpoint, if one exists and is sound. One that is not is set aside and its
/// reason returned (the job then starts over).
pub fn load(c: &Checkpointing) -> (Option<Saved>, Option<String>) {
    remove_temporaries(c);
    let path = c.path();
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return (None, None),
        Err(e) => return (None, Some(set_aside(c, &format!("cannot be read: {e}")))),
    };
    match decode(&bytes, &c.job_key) {
        Ok(saved) => (Some(saved), None),
        Err(why) => (None, Some(set_aside(c, &why))),
    }
}

/// Deletes what a write cut short left of this job's checkpoints (`<key>.<anything>` but
/// the checkpoint itself).
fn remove_temporaries(c: &Checkpointing) {
    let Ok(entries) = std::fs::read_dir(&c.dir) else {
        return;
    };
    let (prefix, name) = (format!("{}.", c.job_key), format!("{}.ckpt", c.job_key));
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        if n.starts_with(&prefix) && n != name && e.path().is_file() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Moves the job's checkpoint into `set-aside/` with a `.why` file; returns the reason as
/// the result records it.
pub fn set_aside(c: &Checkpointing, why: &str) -> String {
    let path = c.path();
    let aside = c.dir.join("set-aside");
    let moved = crate::codec::move_into(&path, &aside);
    let note = match &moved {
        Ok(to) => {
            let _ = std::fs::write(crate::codec::why_path(to), format!("{why}\n"));
            format!(
                "checkpoint {} set aside ({why}): the run started over",
                to.display()
            )
        }
        Err(e) => format!(
            "checkpoint {} unusable ({why}) and not moved ({e}): the run started over",
            path.display()
        ),
    };
    tracing::warn!("{note}");
    note
}

/// Deletes the job's checkpoint (its result is stored).
pub fn remove(dir: &Path, key: &str) {
    let path = path_for(dir, key);
    if let Err(e) = std::fs::remove_file(&path)
        && e.kind() != std::io::ErrorKind::NotFound
    {
        tracing::warn!("cannot delete the checkpoint {}: {e}", path.display());
    }
}

/// A test's fault: the process kills itself (SIGKILL) after the n-th checkpoint written in
/// a phase, or just before the n-th rename. `AOR_CAMPAIGN_KILL_AT=<generation|wall|repose|
/// before-rename>[:n]`; nothing happens when it is unset.
#[derive(Clone, Debug, PartialEq, Eq)]
struct KillAt {
    point: String,
    nth: usize,
}

impl KillAt {
    fn from_env() -> Option<Self> {
        let v = std::env::var("AOR_CAMPAIGN_KILL_AT").ok()?;
        let (point, nth) = v.split_once(':').unwrap_or((&v, "1"));
        Some(Self {
            point: point.to_string(),
            nth: nth.parse().unwrap_or(1),
        })
    }
}

fn kill_self() -> ! {
    let pid = std::process::id().to_string();
    let _ = std::process::Command::new("kill")
        .args(["-KILL", &pid])
        .status();
    std::process::abort()
}

/// What a run's checkpoints have done so far.
#[derive(Clone, Debug, Default)]
pub struct Written {
    pub count: usize,
    /// Unix time and run step of the last one.
    pub last: Option<(f64, u64)>,
    /// Wall time spent writing them, s.
    pub seconds: f64,
}

/// Writes a run's checkpoints when they are due.
pub struct Keeper {
    pub options: Checkpointing,
    last: Instant,
    pub written: Written,
    kill: Option<KillAt>,
    kills_seen: std::collections::HashMap<String, usize>,
}

impl Keeper {
    pub fn new(options: Checkpointing) -> Self {
        Self {
            options,
            last: Instant::now(),
            written: Written::default(),
            kill: KillAt::from_env(),
            kills_seen: Default::default(),
        }
    }

    /// Whether a checkpoint is due at this check.
    pub fn due(&self) -> bool {
        let i = self.options.interval_s;
        self.stopping() || (i > 0.0 && self.last.elapsed().as_secs_f64() >= i)
    }

    pub fn stopping(&self) -> bool {
        self.options.stop.is_raised()
    }

    /// Writes the checkpoint (`phase_point` names where the run stands: generation, wall or
    /// repose). An error is logged and the run goes on without it.
    pub fn write(&mut self, phase_point: &str, run_steps: u64, state: &RunState, world: &[u8]) {
        let started = Instant::now();
        let bytes = encode(&self.options.job_key, run_steps, state, world);
        let path = self.options.path();
        let before_rename = self.hits("before-rename");
        let outcome = if before_rename {
            // The fault between the write and its rename: the temporary file stays behind.
            let tmp = path.with_extension("ckpt.partial");
            let _ = std::fs::write(&tmp, &bytes);
            kill_self()
        } else {
            write_atomically(&path, &bytes)
        };
        match outcome {
            Ok(()) => {
                self.written.count += 1;
                self.written.last = Some((crate::store::now(), run_steps));
            }
            Err(e) => tracing::warn!("cannot write the checkpoint {}: {e}", path.display()),
        }
        self.written.seconds += started.elapsed().as_secs_f64();
        self.last = Instant::now();
        if self.hits(phase_point) {
            kill_self();
        }
    }

    /// Counts a fault point and says whether the test's fault fires there.
    fn hits(&mut self, point: &str) -> bool {
        let Some(k) = &self.kill else { return false };
        if k.point != point {
            return false;
        }
        let n = self.kills_seen.entry(point.to_string()).or_default();
        *n += 1;
        *n == k.nth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncation_corruption_and_another_job_are_named() {
        // A run that ends in its generation: a whole result in a few steps.
        let job = crate::run::Job::from_json(
            r#"{"device":"plane-strain","n_part":10,"rho":10000,
                "stop":{"generation_min_time_s":0.001,"generation_max_time_s":0.002}}"#,
        )
        .unwrap();
        let r = crate::run::run_job(&job, &Default::default()).unwrap();
        let state = RunState {
            result: r,
            stage: Stage::Generation {
                peak: f64::INFINITY,
            },
            vtk: None,
        };
        let bytes = encode("abc", 7, &state, b"world");
        let back = decode(&bytes, "abc").unwrap();
        assert_eq!(back.world, b"world");
        assert_eq!(back.run_steps, 7);
        assert!(matches!(back.state.stage, Stage::Generation { peak } if peak.is_infinite()));
        let short = decode(&bytes[..bytes.len() - 40], "abc").unwrap_err();
        assert!(short.contains("checksum"), "{short}");
        let mut flipped = bytes.clone();
        flipped[40] ^= 1;
        assert!(decode(&flipped, "abc").unwrap_err().contains("checksum"));
        assert!(decode(&bytes, "abd").unwrap_err().contains("another job"));
        assert!(decode(b"not a checkpoint at all, not at all", "abc").is_err());
    }

    #[test]
    fn a_checkpoint_set_aside_twice_keeps_each_reason() {
        let dir = std::env::temp_dir().join(format!("aor-set-aside-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let c = Checkpointing {
            dir: dir.clone(),
            job_key: "k".into(),
            interval_s: 0.0,
            stop: StopFlag::default(),
        };
        for why in ["first reason", "second reason", "third reason"] {
            std::fs::write(c.path(), b"junk").unwrap();
            set_aside(&c, why);
        }
        let aside = dir.join("set-aside");
        let read = |n: &str| std::fs::read_to_string(aside.join(n)).unwrap();
        assert_eq!(read("k.ckpt.why"), "first reason\n");
        assert_eq!(read("k.ckpt.1.why"), "second reason\n");
        assert_eq!(read("k.ckpt.2.why"), "third reason\n");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
