//! Checkpoints end to end: runs killed (SIGKILL) in the generation, while the wall moves,
//! in the repose and between a checkpoint's write and its rename, then finished by
//! `resume`, store the uninterrupted run's result (every field but timings and resume
//! bookkeeping: `RunResult::physics`); so does a potential-particle run resumed on another
//! number of threads; unusable checkpoints (truncated, corrupt, of another job) are set
//! aside with their reason and the run starts over; a second Ctrl-C of the local pool
//! leaves the running job `interrupted` with its checkpoint, and `resume` finishes it.
//!
//! The kills come from the program itself (`AOR_CAMPAIGN_KILL_AT=<point>:<n>`: SIGKILL
//! after the n-th checkpoint written at that point), so that each lands where it is meant
//! to; the interval 0.000001 s writes a checkpoint at every check (every 1,000 steps).

mod campaign_support;

use aor_campaign::run::RunResult;
use campaign_support::{binary, stderr, temp_dir, write_campaign};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// 40 grains, the wall at 3x the reference speed: its travel spans several checks.
const JOB: &str = r#"{"device": "plane-strain", "n_part": 40, "rho": 10000,
    "wall_speed_factor": 3,
    "stop": {"generation_min_time_s": 0.1, "repose_min_time_s": 0.1}}"#;

const EVERY_CHECK: &str = "0.000001";

fn campaign(name: &str, job: &str) -> String {
    format!(
        r#"{{"name": "{name}", "description": "checkpoint test", "base": {job}, "vary": [], "seeds": 1}}"#
    )
}

fn aor(args: &[&str], env: Option<(&str, &str)>) -> Output {
    let mut c = binary();
    c.args(args);
    if let Some((k, v)) = env {
        c.env(k, v);
    }
    c.output().expect("the binary starts")
}

/// The stored results of a database, as `RunResult`s.
fn stored(db: &Path) -> Vec<RunResult> {
    let conn = rusqlite::Connection::open(db).unwrap();
    let mut stmt = conn
        .prepare("SELECT result_json FROM results ORDER BY job_id")
        .unwrap();
    stmt.query_map([], |r| r.get::<_, String>(0))
        .unwrap()
        .map(|t| serde_json::from_str(&t.unwrap()).unwrap())
        .collect()
}

fn job_states(db: &Path) -> Vec<(String, i64)> {
    let conn = rusqlite::Connection::open(db).unwrap();
    let mut stmt = conn
        .prepare("SELECT state, attempts FROM jobs ORDER BY id")
        .unwrap();
    stmt.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect()
}

fn checkpoint_files(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default()
}

/// A database in a folder of its own under `dir` (its own sample cache and work folder).
fn own_db(dir: &Path, name: &str) -> PathBuf {
    let d = dir.join(name);
    std::fs::create_dir_all(&d).unwrap();
    d.join("aor.sqlite")
}

/// The campaign run once, uninterrupted, without checkpoints.
fn reference(dir: &Path, file: &Path) -> RunResult {
    let db = own_db(dir, "reference");
    let out = aor(
        &[
            "submit",
            file.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--workers",
            "1",
            "--checkpoint-interval",
            "0",
        ],
        None,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    stored(&db).remove(0)
}

#[test]
fn runs_killed_at_every_point_are_finished_by_resume_bit_for_bit() {
    let dir = temp_dir("ckpt-kill");
    let file = write_campaign(&dir, "ck.json", &campaign("ck", JOB));
    let want = reference(&dir, &file);
    assert_eq!(want.status, aor_campaign::scene::RunStatus::Settled);
    for point in ["generation:3", "wall:2", "repose:2", "before-rename:9"] {
        let db = own_db(&dir, &point.replace(':', "-"));
        let db_arg = db.to_str().unwrap();
        let args = |cmd: &'static str| {
            let mut a = vec![cmd];
            if cmd == "submit" {
                a.push(file.to_str().unwrap());
            }
            a.extend(["--db", db_arg, "--workers", "1"]);
            a.extend(["--checkpoint-interval", EVERY_CHECK]);
            a
        };
        let killed = aor(&args("submit"), Some(("AOR_CAMPAIGN_KILL_AT", point)));
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(
            killed.status.signal(),
            Some(9),
            "{point}: submit was not killed: {}",
            stderr(&killed)
        );
        assert_eq!(job_states(&db)[0].0, "running", "{point}");
        let checkpoints = db.with_file_name("ck.work").join("checkpoints");
        let resumed = aor(&args("resume"), None);
        assert!(resumed.status.success(), "{point}: {}", stderr(&resumed));
        assert_eq!(job_states(&db), vec![("done".to_string(), 2)], "{point}");
        let got = stored(&db).remove(0);
        assert_eq!(
            got.physics(),
            want.physics(),
            "{point}: the resumed run differs"
        );
        assert_eq!(got.resumed_from_steps.len(), 1, "{point}");
        assert!(got.resumed_from_steps[0] > 0, "{point}");
        assert!(got.checkpoints_set_aside.is_empty(), "{point}");
        // The checkpoint (and what a cut write left) is gone once the result is stored.
        assert_eq!(
            checkpoint_files(&checkpoints),
            Vec::<PathBuf>::new(),
            "{point}"
        );
    }
}

fn simulate(dir: &Path, job: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = binary();
    c.current_dir(dir).args([
        "simulate",
        "--job",
        job.to_str().unwrap(),
        "--json",
        "--no-cache",
        "--checkpoint-interval",
        EVERY_CHECK,
    ]);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn result_of(out: &Output) -> RunResult {
    assert!(out.status.success(), "{}", stderr(out));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_potential_particle_run_resumes_bit_for_bit_on_another_thread_count() {
    let dir = temp_dir("ckpt-potential");
    let job = dir.join("job.json");
    std::fs::write(
        &job,
        r#"{"device": "plane-strain", "model": "potential", "n_part": 40, "seed": 3,
            "rho": 10000, "wall_speed_factor": 1000,
            "contact": {"damping": "ratio"},
            "stop": {"generation_min_time_s": 0.1, "repose_min_time_s": 0.1}}"#,
    )
    .unwrap();
    let want = result_of(&simulate(&dir, &job, &[("RAYON_NUM_THREADS", "1")]));
    let killed = simulate(
        &dir,
        &job,
        &[
            ("RAYON_NUM_THREADS", "1"),
            ("AOR_CAMPAIGN_KILL_AT", "repose:2"),
        ],
    );
    assert!(!killed.status.success());
    let got = result_of(&simulate(&dir, &job, &[("RAYON_NUM_THREADS", "2")]));
    assert_eq!(got.physics(), want.physics());
    assert_eq!(got.resumed_from_steps.len(), 1);
    assert!(got.resumed_from_steps[0] > want.steps_generation);
}

#[test]
fn unusable_checkpoints_are_set_aside_with_their_reason_and_the_run_starts_over() {
    let dir = temp_dir("ckpt-bad");
    let job = dir.join("job.json");
    std::fs::write(
        &job,
        JOB.replace("\"n_part\": 40", "\"n_part\": 40, \"seed\": 3"),
    )
    .unwrap();
    let other = dir.join("other.json");
    std::fs::write(
        &other,
        JOB.replace("\"n_part\": 40", "\"n_part\": 40, \"seed\": 4"),
    )
    .unwrap();
    let want = result_of(&simulate(&dir, &job, &[]));
    let checkpoints = dir.join(".aor-checkpoints");
    let kill = [("AOR_CAMPAIGN_KILL_AT", "generation:2")];
    // A checkpoint of each job.
    assert!(!simulate(&dir, &other, &kill).status.success());
    let of_other = checkpoint_files(&checkpoints).remove(0);
    let foreign = std::fs::read(&of_other).unwrap();
    std::fs::remove_file(&of_other).unwrap();
    assert!(!simulate(&dir, &job, &kill).status.success());
    let path = checkpoint_files(&checkpoints).remove(0);
    let good = std::fs::read(&path).unwrap();

    let mut corrupt = good.clone();
    let middle = corrupt.len() / 2;
    corrupt[middle] ^= 0x10;
    let cases: [(&str, Vec<u8>, &str); 3] = [
        ("truncated", good[..good.len() / 2].to_vec(), "checksum"),
        ("corrupt", corrupt, "checksum"),
        ("foreign", foreign, "another job"),
    ];
    for (what, bytes, reason) in cases {
        std::fs::write(&path, &bytes).unwrap();
        let got = result_of(&simulate(&dir, &job, &[]));
        assert_eq!(got.physics(), want.physics(), "{what}");
        assert!(got.resumed_from_steps.is_empty(), "{what}");
        assert_eq!(got.checkpoints_set_aside.len(), 1, "{what}");
        assert!(
            got.checkpoints_set_aside[0].contains(reason),
            "{what}: {:?}",
            got.checkpoints_set_aside
        );
        let aside = checkpoints.join("set-aside");
        let why = std::fs::read_dir(&aside)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".why"))
            .map(|e| std::fs::read_to_string(e.path()).unwrap())
            .collect::<Vec<_>>();
        assert!(why.iter().any(|w| w.contains(reason)), "{what}: {why:?}");
        std::fs::remove_dir_all(&aside).unwrap();
    }
}

/// Sends `signal` to the process `pid`.
fn send(signal: &str, pid: u32) {
    let ok = Command::new("kill")
        .args([signal, &pid.to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn a_second_ctrl_c_leaves_the_running_job_interrupted_and_resume_finishes_it() {
    let dir = temp_dir("ckpt-ctrl-c");
    // A longer run (a repose of at least 8 s, about 2 s of wall time): the signals find
    // it running.
    let slow = JOB.replace(
        "\"repose_min_time_s\": 0.1",
        "\"repose_min_time_s\": 8, \"repose_max_time_s\": 20",
    );
    let file = write_campaign(&dir, "slow.json", &campaign("slow", &slow));
    let want = reference(&dir, &file);
    let db = own_db(&dir, "interrupted");
    let db_arg = db.to_str().unwrap();
    let child = binary()
        .args([
            "submit",
            file.to_str().unwrap(),
            "--db",
            db_arg,
            "--workers",
            "1",
        ])
        .args(["--checkpoint-interval", "0"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    // Into the collapse: the generation takes about a third of the run.
    loop {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the job never ran"
        );
        std::thread::sleep(Duration::from_millis(50));
        if db.exists()
            && let Ok(states) = std::panic::catch_unwind(|| job_states(&db))
            && states.first().is_some_and(|s| s.0 == "running")
        {
            break;
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    send("-INT", child.id());
    std::thread::sleep(Duration::from_millis(100));
    send("-INT", child.id());
    let out = child.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(130), "{log}");
    assert_eq!(job_states(&db)[0].0, "interrupted", "{log}");
    assert!(log.contains("stopped with a checkpoint"), "{log}");
    let checkpoints = db.with_file_name("slow.work").join("checkpoints");
    assert_eq!(checkpoint_files(&checkpoints).len(), 1);
    // `status` shows the job and where it stopped.
    let status = aor(&["status", "--db", db_arg, "--json"], None);
    let listed: Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(listed[0]["interrupted"], 1);
    assert_eq!(listed[0]["progress"][0]["record"]["state"], "interrupted");
    let resumed = aor(&["resume", "--db", db_arg, "--workers", "1"], None);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let got = stored(&db).remove(0);
    assert_eq!(got.physics(), want.physics());
    assert_eq!(got.resumed_from_steps.len(), 1);
    assert!(checkpoint_files(&checkpoints).is_empty());
}
