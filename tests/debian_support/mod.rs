//! Tests that need a Debian package (Chromium, LAMMPS): install it with apt-get when it is
//! missing and the test runs as root, and say whether the test ran or why it was skipped,
//! on the terminal and in a verdict file (`.ci/run` prints those files).
// Each test file uses a different part of this module.
#![allow(dead_code)]

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Says `line` on the terminal (past the test harness's capture) and appends it to the file
/// named by the environment variable `env`, when set.
pub fn verdict(env: &str, line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
    if let Some(path) = std::env::var_os(env) {
        let _ = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .and_then(|mut f| writeln!(f, "{line}"));
    }
}

pub fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Runs apt-get with `args`, its output appended to `log`; whether it succeeded.
fn apt_get(args: &[&str], log: &Path) -> bool {
    let Ok(file) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
    else {
        return false;
    };
    let Ok(err) = file.try_clone() else {
        return false;
    };
    Command::new("apt-get")
        .args(args)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err)
        .status()
        .is_ok_and(|s| s.success())
}

/// Installs Debian's `package` (as root: `install`, and `update` then `install` again only
/// when the first install fails); the reason when it cannot.
pub fn apt_install(package: &str) -> Result<(), String> {
    if !is_root() {
        return Err(format!(
            "{package} is not installed and installing it needs root"
        ));
    }
    if which::which("apt-get").is_err() {
        return Err(format!(
            "{package} is not installed and there is no apt-get"
        ));
    }
    let log = std::env::temp_dir().join(format!("aor-campaign-{package}-apt.log"));
    let _ = std::fs::remove_file(&log);
    let install = ["install", "-y", "-q", package];
    let _ = writeln!(std::io::stderr(), "installing {package} (apt-get)");
    let installed =
        apt_get(&install, &log) || (apt_get(&["update", "-q"], &log) && apt_get(&install, &log));
    if installed {
        return Ok(());
    }
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    Err(format!(
        "apt-get install {package} failed: {}",
        lines[lines.len().saturating_sub(2)..].join(" ")
    ))
}
