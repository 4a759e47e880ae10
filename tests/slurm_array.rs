//! Against a real single-node Slurm that `tests/slurm/start.sh` installs (Debian packages)
//! and starts from nothing: the tiny campaign submitted as a job array reports the same
//! statistics as the local pool (timing aside); an array cancelled halfway is finished by
//! `resume --executor slurm`, which submits only the jobs without a result, and every
//! job is done exactly once. Where Slurm cannot be installed or started the test says
//! "SLURM TEST SKIPPED: <why>" (and "SLURM TEST RAN: ..." when it ran), on the terminal
//! and in the file `$AOR_SLURM_VERDICT` when set (`.ci/run` prints it).

mod campaign_support;

use campaign_support::{TINY, binary, stderr, stdout, temp_dir, write_campaign};
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The daemons of `start.sh`; stopped (by `stop.sh`, by pid) when dropped.
struct Slurm {
    conf: String,
}

impl Drop for Slurm {
    fn drop(&mut self) {
        let _ = Command::new(script("stop.sh")).status();
    }
}

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/slurm")
        .join(name)
}

/// Starts (or reuses our own running) Slurm; the reason when it cannot.
fn start() -> Result<Slurm, String> {
    let out = Command::new(script("start.sh"))
        .output()
        .map_err(|e| format!("cannot run tests/slurm/start.sh: {e}"))?;
    let err = stderr(&out);
    if !out.status.success() {
        return Err(err
            .lines()
            .find_map(|l| l.strip_prefix("cannot start Slurm: "))
            .unwrap_or(err.trim())
            .to_string());
    }
    let conf = stdout(&out)
        .lines()
        .find_map(|l| l.strip_prefix("SLURM_CONF="))
        .ok_or("start.sh printed no SLURM_CONF")?
        .to_string();
    Ok(Slurm { conf })
}

/// Says on the terminal (past the test harness's capture) and in `$AOR_SLURM_VERDICT`.
fn verdict(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
    if let Some(path) = std::env::var_os("AOR_SLURM_VERDICT") {
        let _ = std::fs::write(path, format!("{line}\n"));
    }
}

fn aor(slurm: &Slurm, args: &[&str]) -> Output {
    let out = binary()
        .args(args)
        .env("SLURM_CONF", &slurm.conf)
        .output()
        .expect("the binary starts");
    assert!(
        out.status.success(),
        "aor-campaign {args:?}: {}",
        stderr(&out)
    );
    out
}

fn squeue_has(slurm: &Slurm, array: &str) -> bool {
    let out = Command::new("squeue")
        .args(["-h", "-j", array])
        .env("SLURM_CONF", &slurm.conf)
        .output()
        .unwrap();
    out.status.success() && !stdout(&out).trim().is_empty()
}

fn wait_for(slurm: &Slurm, array: &str) {
    let t = Instant::now();
    while squeue_has(slurm, array) {
        assert!(
            t.elapsed() < Duration::from_secs(150),
            "array {array} still queued after 150 s"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// The report as JSON, without the metrics that measure time (wall clock, and the
/// Cundall number, which is steps per second).
fn report_without_timing(slurm: &Slurm, db: &str) -> Value {
    let mut r: Value = serde_json::from_str(&stdout(&aor(
        slurm,
        &["report", "--db", db, "--format", "json"],
    )))
    .unwrap();
    let timing = ["wall_s_total", "cundall_number"];
    for campaign in r.as_array_mut().unwrap() {
        let metrics: Vec<String> = serde_json::from_value(campaign["metrics"].clone()).unwrap();
        let keep: Vec<usize> = (0..metrics.len())
            .filter(|&i| !timing.contains(&metrics[i].as_str()))
            .collect();
        assert!(keep.len() + timing.len() == metrics.len());
        campaign["metrics"] = keep
            .iter()
            .map(|&i| Value::from(metrics[i].clone()))
            .collect();
        for g in campaign["groups"].as_array_mut().unwrap() {
            let stats = g["stats"].as_array().unwrap().clone();
            g["stats"] = keep.iter().map(|&i| stats[i].clone()).collect();
        }
    }
    r
}

fn status(slurm: &Slurm, db: &str) -> Value {
    let v: Value =
        serde_json::from_str(&stdout(&aor(slurm, &["status", "--db", db, "--json"]))).unwrap();
    v[0].clone()
}

fn count_files(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |d| {
        d.filter_map(|e| e.ok())
            .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
            .count()
    })
}

#[test]
fn a_campaign_runs_as_a_slurm_array_and_a_cancelled_one_is_resumed() {
    // One test run at a time on this machine uses (and stops) the test's Slurm.
    let lock =
        std::fs::File::create(std::env::temp_dir().join("aor-campaign-slurm-test.lock")).unwrap();
    lock.lock().unwrap();
    let t0 = Instant::now();
    let slurm = match start() {
        Ok(s) => s,
        Err(why) => {
            verdict(&format!("SLURM TEST SKIPPED: {why}"));
            return;
        }
    };
    let started_in = t0.elapsed();
    let dir = temp_dir("slurm-array");
    let file = write_campaign(&dir, "tiny.json", TINY);
    let file = file.to_str().unwrap();
    let db = |name: &str| {
        std::fs::create_dir_all(dir.join(name)).unwrap();
        dir.join(name).join("aor.sqlite").display().to_string()
    };

    // The reference: the local pool.
    let local = db("local");
    aor(&slurm, &["submit", file, "--db", &local, "--workers", "2"]);
    let reference = report_without_timing(&slurm, &local);

    // The whole campaign as one array.
    let whole = db("whole");
    let out = aor(
        &slurm,
        &["submit", file, "--db", &whole, "--executor", "slurm"],
    );
    let array = stdout(&out).trim().to_string();
    assert!(
        stderr(&out).contains(&format!(
            "submitted Slurm array {array}: 8 job(s) in 8 task(s)"
        )),
        "{}",
        stderr(&out)
    );
    let sbatch = std::fs::read_to_string(dir.join("whole/tiny.work/submit-1.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --array=0-7"), "{sbatch}");
    assert!(sbatch.contains("worker --manifest"));
    wait_for(&slurm, &array);
    let s = status(&slurm, &whole);
    assert_eq!(
        (s["done"].as_u64(), s["pending"].as_u64()),
        (Some(8), Some(0)),
        "{s}"
    );
    assert_eq!(s["slurm"]["arrays"], serde_json::json!([array]));
    assert_eq!(report_without_timing(&slurm, &whole), reference);

    // Cancelled halfway, then resumed. One task at a time (each asks for every CPU), so
    // the cancel finds jobs done and jobs not yet run.
    let cpus = std::thread::available_parallelism()
        .unwrap()
        .get()
        .to_string();
    let cut = db("cut");
    let cut_dir = dir.join("cut/tiny.work");
    let out = aor(
        &slurm,
        &[
            "submit",
            file,
            "--db",
            &cut,
            "--executor",
            "slurm",
            "--cpus-per-task",
            &cpus,
        ],
    );
    let first = stdout(&out).trim().to_string();
    let t = Instant::now();
    while count_files(&cut_dir.join("results")) + count_files(&cut_dir.join("collected")) < 2 {
        assert!(t.elapsed() < Duration::from_secs(90), "no result came back");
        std::thread::sleep(Duration::from_millis(200));
    }
    let s = status(&slurm, &cut);
    let (queued, running) = (
        s["slurm"]["queued"].as_u64().unwrap(),
        s["slurm"]["running"].as_u64().unwrap(),
    );
    assert!(queued >= 1 && running <= 1, "one task at a time: {s}");
    let cancel = Command::new("scancel")
        .arg(&first)
        .env("SLURM_CONF", &slurm.conf)
        .status()
        .unwrap();
    assert!(cancel.success());
    wait_for(&slurm, &first);
    let s = status(&slurm, &cut);
    let done = s["done"].as_u64().unwrap();
    assert!((2..8).contains(&done), "cancelled halfway: {s}");
    assert_eq!(s["slurm"]["not_in_queue"].as_u64(), Some(8 - done), "{s}");
    let out = aor(&slurm, &["resume", "--db", &cut, "--executor", "slurm"]);
    let second = stdout(&out).trim().to_string();
    assert_ne!(second, first);
    assert!(
        stderr(&out).contains(&format!(
            "submitted Slurm array {second}: {} job(s)",
            8 - done
        )),
        "only the jobs without a result: {}",
        stderr(&out)
    );
    wait_for(&slurm, &second);
    let s = status(&slurm, &cut);
    assert_eq!(
        (s["done"].as_u64(), s["failed"].as_u64()),
        (Some(8), Some(0)),
        "{s}"
    );
    assert_eq!(s["slurm"]["arrays"], serde_json::json!([first, second]));
    // Exactly once: one result row per job, each recorded once, no second result file.
    let store = aor_campaign::store::Store::open(Path::new(&cut)).unwrap();
    assert_eq!(store.consistency().unwrap(), (8, 8, 0));
    let rows = store.job_rows(Some("tiny")).unwrap();
    assert!(rows.iter().all(|r| r.state == "done" && r.attempts == 1));
    assert_eq!(count_files(&cut_dir.join("skipped")), 0);
    assert_eq!(count_files(&cut_dir.join("quarantine")), 0);
    assert_eq!(report_without_timing(&slurm, &cut), reference);
    // Nothing left to submit.
    let out = aor(&slurm, &["resume", "--db", &cut, "--executor", "slurm"]);
    assert!(stdout(&out).trim().is_empty());
    assert!(
        stderr(&out).contains("nothing to submit"),
        "{}",
        stderr(&out)
    );
    drop(slurm);
    verdict(&format!(
        "SLURM TEST RAN: Slurm up in {:.1} s; array {array}: 8 jobs, same report as the local pool; \
         array {first} cancelled after {done} job(s), resumed as array {second}: 8 done once each; {:.0} s in all",
        started_in.as_secs_f64(),
        t0.elapsed().as_secs_f64()
    ));
}
