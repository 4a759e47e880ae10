//! `calibrate` end to end on a tiny fixture (small plane-strain runs through the local
//! pool): killed (SIGKILL) in the middle of a round and run again, it reaches the same
//! answer, rounds and validation as a calibration that was never stopped; its runs are
//! ordinary jobs of the campaign named after it; `report --calibration` and `chart
//! calibration` read the stored record; a bad file names the field.

mod campaign_support;

use campaign_support::{binary, run, stderr, stdout, temp_dir, write_campaign};
use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

/// 60 grains: about a second a run. Two seeds per point, four design points, budget 14,
/// two validation runs: about 20 runs in all.
const FILE: &str = campaign_support::TINY_CALIBRATION;

fn calibrate(dir: &Path, db: &str) -> std::process::Output {
    let file = dir.join("tiny-cal.json");
    run(&[
        "calibrate",
        file.to_str().unwrap(),
        "--db",
        db,
        "--workers",
        "2",
        "--format",
        "json",
    ])
}

fn done_jobs(db: &Path) -> i64 {
    let Ok(conn) = rusqlite::Connection::open(db) else {
        return 0;
    };
    conn.query_row("SELECT count(*) FROM jobs WHERE state = 'done'", [], |r| {
        r.get(0)
    })
    .unwrap_or(0)
}

#[test]
fn a_calibration_killed_mid_round_reaches_the_same_answer_as_one_never_stopped() {
    let dir = temp_dir("calibrate-kill");
    write_campaign(&dir, "tiny-cal.json", FILE);
    let whole_db = dir.join("whole.sqlite");
    let whole = calibrate(&dir, whole_db.to_str().unwrap());
    assert!(whole.status.success(), "{}", stderr(&whole));
    let answer: Value = serde_json::from_str(&stdout(&whole)).unwrap();

    // Killed once the design round is done and the next round has started.
    let killed_db = dir.join("killed.sqlite");
    let mut child = binary()
        .args([
            "calibrate",
            dir.join("tiny-cal.json").to_str().unwrap(),
            "--db",
            killed_db.to_str().unwrap(),
            "--workers",
            "2",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while done_jobs(&killed_db) < 9 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the kill"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done_at_kill = done_jobs(&killed_db);
    let again = calibrate(&dir, killed_db.to_str().unwrap());
    assert!(again.status.success(), "{}", stderr(&again));
    let resumed: Value = serde_json::from_str(&stdout(&again)).unwrap();
    assert_eq!(resumed, answer, "the resumed calibration's report");
    assert!(done_jobs(&killed_db) > done_at_kill);
    assert_eq!(done_jobs(&killed_db), done_jobs(&whole_db));

    // The answer is complete: the budget holds, every round is there, the validation ran.
    let runs = answer["runs_used"].as_u64().unwrap();
    assert!(runs <= 14 + 2, "{answer}");
    assert_eq!(answer["state"], "done");
    assert_eq!(answer["rounds"][0]["kind"], "Design");
    assert!(answer["targets"][0]["validation"]["n"].as_u64().unwrap() >= 1);
    let mean = answer["parameters"][0]["mean"].as_f64().unwrap();
    assert!((15.0..=45.0).contains(&mean), "{answer}");

    // The stored record serves report and chart; the runs are the campaign's jobs.
    let db = whole_db.to_str().unwrap();
    let table = run(&["report", "--db", db, "--calibration", "tiny-cal"]);
    assert!(table.status.success(), "{}", stderr(&table));
    assert!(stdout(&table).contains("contact.phi_pp.normal.mean"));
    let status = run(&["status", "--db", db, "--json"]);
    assert!(stdout(&status).contains("tiny-cal"), "{}", stdout(&status));
    let svg = dir.join("cal.svg");
    let chart = run(&[
        "chart",
        "calibration",
        "--db",
        db,
        "--calibration",
        "tiny-cal",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(chart.status.success(), "{}", stderr(&chart));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("convergence") && text.contains("<svg"));
    let missing = run(&["report", "--db", db, "--calibration", "nope"]);
    assert!(
        stderr(&missing).contains("tiny-cal"),
        "{}",
        stderr(&missing)
    );
}

#[test]
fn a_bad_calibration_file_names_the_field() {
    let dir = temp_dir("calibrate-errors");
    let cases = [
        (
            FILE.replace("contact.phi_pp.normal.mean", "contact.phi_pp.normal.men"),
            "parameters[0]: path: contact.phi_pp.normal.men is not in the job",
        ),
        (
            FILE.replace("\"aor_deg\"", "\"aor_dge\""),
            "targets[0]: metric",
        ),
        (
            FILE.replace("\"budget_runs\": 14", "\"budget_runs\": 5"),
            "budget_runs: the first round",
        ),
        (
            FILE.replace("\"min\": 15", "\"min\": 95"),
            "parameters[0]: min/max",
        ),
        (
            FILE.replace(
                "\"seeds_per_point\": 2",
                "\"seeds_per_point\": 2, \"extra\": 1",
            ),
            "unknown field `extra`",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let file = write_campaign(&dir, &format!("bad{i}.json"), text);
        let db = dir.join("bad.sqlite");
        let o = run(&[
            "calibrate",
            file.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(expected), "{expected}: {}", stderr(&o));
        assert!(!db.exists(), "nothing is written for a bad file");
    }
    // Calibrating phi_pp without fixing phi_gen is allowed, with a warning.
    let parsed =
        aor_campaign::calibrate::parse("f.json", &FILE.replace(", \"phi_gen\": 30", "")).unwrap();
    assert!(
        parsed.warnings[0].contains("phi_gen"),
        "{:?}",
        parsed.warnings
    );
}

#[test]
fn the_shipped_calibration_files_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("calibrations");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let cal = aor_campaign::calibrate::load(&path).unwrap();
            assert!(
                cal.warnings.is_empty(),
                "{}: {:?}",
                path.display(),
                cal.warnings
            );
            seen += 1;
        }
    }
    assert!(seen >= 1, "no calibration file in {}", dir.display());
}
