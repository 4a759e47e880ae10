//! Shared by the campaign tests: the tiny fixture campaign, temporary directories, the
//! binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const TINY: &str = include_str!("tiny.json");
/// A calibration of small plane-strain runs (about 20 runs of a second).
pub const TINY_CALIBRATION: &str = include_str!("tiny-cal.json");

/// A fresh directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aor-campaign-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `text` as a campaign file in `dir`.
pub fn write_campaign(dir: &Path, file: &str, text: &str) -> PathBuf {
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

pub fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
}

/// Runs the binary to completion with `args`.
pub fn run(args: &[&str]) -> Output {
    binary().args(args).output().expect("the binary starts")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}
