//! The crash test, end to end: `submit` in a child process, SIGKILLed while jobs run;
//! `resume` finishes the campaign with every job done exactly once; `status` and `report`
//! work while a campaign runs in another process.

mod campaign_support;

use aor_campaign::store::Store;
use campaign_support::{TINY, binary, run, stderr, stdout, temp_dir, write_campaign};
use std::process::Stdio;
use std::time::{Duration, Instant};

#[test]
fn a_killed_submit_is_finished_by_resume_with_each_job_done_once() {
    let dir = temp_dir("crash");
    // Six seeds of the tiny fixture (24 jobs): a few seconds of work, so that the kill
    // finds jobs running even when `status` and `report` are slow to start.
    assert!(TINY.contains(r#""seeds": 2"#));
    let text = TINY.replace(r#""seeds": 2"#, r#""seeds": 6"#);
    let file = write_campaign(&dir, "tiny.json", &text);
    let db = dir.join("aor.sqlite");
    let db_arg = db.to_str().unwrap();
    let mut child = binary()
        .args([
            "submit",
            file.to_str().unwrap(),
            "--db",
            db_arg,
            "--workers",
            "2",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until one job is done and others are running, then kill without warning.
    let started = Instant::now();
    loop {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the campaign never got going"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "submit ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(100));
        if !db.exists() {
            continue;
        }
        let Ok(store) = Store::open(&db) else {
            continue;
        };
        let Ok(c) = store.counts("tiny") else {
            continue;
        };
        if c.done >= 1 && c.running >= 1 {
            // `status` and `report` work while the campaign runs in the other process.
            let status = run(&["status", "--db", db_arg, "--json"]);
            assert!(status.status.success(), "{}", stderr(&status));
            let listed: serde_json::Value = serde_json::from_str(&stdout(&status)).unwrap();
            assert_eq!(listed[0]["campaign"], "tiny");
            assert!(listed[0]["done"].as_u64().unwrap() >= 1);
            let report = run(&["report", "--db", db_arg]);
            assert!(report.status.success(), "{}", stderr(&report));
            assert!(stdout(&report).contains("aor_deg"));
            if store.counts("tiny").unwrap().running >= 1 {
                break;
            }
        }
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let store = Store::open(&db).unwrap();
    let at_kill = store.counts("tiny").unwrap();
    assert!(
        at_kill.running >= 1,
        "a job was running at the kill: {at_kill:?}"
    );
    assert!(at_kill.done < 24);
    // The owner is gone: resume reclaims its leases at once (no 30 s wait).
    let t = Instant::now();
    let out = run(&["resume", "--db", db_arg, "--workers", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("reclaimed"), "{}", stderr(&out));
    assert!(t.elapsed() < Duration::from_secs(100));
    let c = store.counts("tiny").unwrap();
    assert_eq!((c.done, c.pending, c.running, c.failed), (24, 0, 0, 0));
    // One result row per job, none for a job that is not done.
    assert_eq!(store.consistency().unwrap(), (24, 24, 0));
    let rows = store.job_rows(Some("tiny")).unwrap();
    assert!(
        rows.iter()
            .all(|r| r.state == "done" && !r.result.is_empty())
    );
    // Interrupted jobs were run again; the others once.
    assert!(rows.iter().any(|r| r.attempts == 2));
    assert!(rows.iter().all(|r| r.attempts <= 2));
    // The report sees all 24 runs.
    let out = run(&[
        "report",
        "--db",
        db_arg,
        "--format",
        "json",
        "--metrics",
        "aor_deg",
    ]);
    let reports: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let groups = reports[0]["groups"].as_array().unwrap();
    let counted: u64 = groups
        .iter()
        .map(|g| {
            ["settled", "not_settled", "unstable", "failed", "unfinished"]
                .iter()
                .map(|k| g[k].as_u64().unwrap())
                .sum::<u64>()
        })
        .sum();
    assert_eq!(counted, 24);
    assert!(
        groups
            .iter()
            .all(|g| g["unfinished"] == 0 && g["failed"] == 0)
    );
    // Submitting the same file again adds nothing and runs nothing.
    let again = run(&["submit", file.to_str().unwrap(), "--db", db_arg]);
    assert!(
        stderr(&again).contains("0 new, 24 already registered"),
        "{}",
        stderr(&again)
    );
    assert_eq!(store.consistency().unwrap(), (24, 24, 0));
}
