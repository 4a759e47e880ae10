//! The status page's handlers against the real binary: every page of a finished fixture
//! campaign renders, the token is required, the export links give what `export` gives, a
//! database being written by a running `submit` is read without an error or a lock, and the
//! two controls (retry a failed job, cancel pending jobs) write only with the token.

mod campaign_support;
mod serve_support;

use campaign_support::{TINY, binary, run, stderr, stdout, temp_dir, write_campaign};
use serve_support::{Server, request, run_count};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

const TOKEN: &str = "test-token-0123456789";

fn serve(db: &Path) -> Server {
    serve_support::serve(binary(), db, TOKEN, &db.with_file_name("serve.err"))
}

fn get(port: u16, path: &str) -> (u16, String) {
    let sep = if path.contains('?') { '&' } else { '?' };
    request(port, "GET", &format!("{path}{sep}token={TOKEN}"))
}

fn submit_done(dir: &Path, text: &str) -> std::path::PathBuf {
    let file = write_campaign(dir, "tiny.json", text);
    let db = dir.join("aor.sqlite");
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--workers",
        "2",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    db
}

#[test]
fn every_page_renders_with_the_token_and_none_without() {
    let dir = temp_dir("serve-pages");
    let db = submit_done(&dir, TINY);
    let server = serve(&db);
    let port = server.port;
    for path in ["/", "/campaign/tiny", "/run/1"] {
        assert_eq!(
            request(port, "GET", path).0,
            401,
            "{path} without the token"
        );
        let bad = format!("{path}?token=not-{TOKEN}");
        assert_eq!(
            request(port, "GET", &bad).0,
            401,
            "{path} with a wrong token"
        );
    }
    let (code, home) = get(port, "/");
    assert_eq!(code, 200);
    assert!(home.contains("/campaign/tiny?token="), "{home}");
    let (code, page) = get(port, "/campaign/tiny");
    assert_eq!(code, 200);
    assert!(page.contains(r#"data-runs="8""#));
    assert!(page.contains(r#"id="report""#) && page.contains("95 % confidence interval"));
    assert!(page.matches("<figure><svg").count() >= 4, "the charts");
    assert!(page.contains(r#"id="runs""#));
    for id in 1..=8 {
        let (code, run_page) = get(port, &format!("/run/{id}"));
        assert_eq!(code, 200, "run {id}");
        assert!(run_page.contains("Job (filled)") && run_page.contains("Result"));
    }
    // A settled heap's profile with its fit.
    let (_, run_page) = get(port, "/run/2");
    assert!(run_page.contains("Heap profile") && run_page.contains("<svg"));
    assert_eq!(get(port, "/campaign/nope").0, 404);
    assert_eq!(get(port, "/run/999").0, 404);
    // The export links give what `export` gives.
    for format in ["csv", "json"] {
        let (code, body) = get(port, &format!("/campaign/tiny/runs.{format}"));
        assert_eq!(code, 200);
        let out = run(&["export", "--db", db.to_str().unwrap(), "--format", format]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(body.trim_end(), stdout(&out).trim_end(), "{format}");
    }
}

#[test]
fn a_database_written_by_a_running_submit_is_read_without_error() {
    let dir = temp_dir("serve-busy");
    // Four seeds on one worker: about 15 s of runs, each finishing with a write.
    let text = TINY.replace(r#""seeds": 2"#, r#""seeds": 4"#);
    let file = write_campaign(&dir, "tiny.json", &text);
    let db = dir.join("aor.sqlite");
    // Registered first, so that the page has a campaign from the start.
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--no-run",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut submit = binary()
        .args(["resume", "--db", db.to_str().unwrap(), "--workers", "1"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let server = serve(&db);
    let started = Instant::now();
    let mut seen = Vec::new();
    while started.elapsed() < Duration::from_secs(90) {
        let (code, page) = get(server.port, "/campaign/tiny");
        assert_eq!(code, 200, "{page}");
        seen.push(run_count(&page));
        assert_eq!(get(server.port, "/").0, 200);
        if submit.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(submit.wait().unwrap().success());
    assert!(seen.len() >= 3, "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert!(
        seen.first() < seen.last(),
        "runs finished while the page was read: {seen:?}"
    );
    assert_eq!(get(server.port, "/campaign/tiny").0, 200);
}

#[test]
fn the_controls_write_only_with_the_token() {
    let dir = temp_dir("serve-controls");
    let db = submit_done(&dir, TINY);
    // One failed job, and a second campaign registered but not run.
    let raw = rusqlite::Connection::open(&db).unwrap();
    raw.execute(
        "UPDATE jobs SET state = 'failed', error = 'boom' WHERE id = 3",
        [],
    )
    .unwrap();
    let other = write_campaign(&dir, "other.json", &TINY.replace(r#""tiny""#, r#""other""#));
    let out = run(&[
        "submit",
        other.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--no-run",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let state = |id: i64| -> String {
        raw.query_row("SELECT state FROM jobs WHERE id = ?1", [id], |r| r.get(0))
            .unwrap()
    };
    let server = serve(&db);
    let port = server.port;
    let (_, page) = get(port, "/run/3");
    assert!(page.contains("Retry") && page.contains("confirm("));
    assert_eq!(request(port, "POST", "/run/3/retry").0, 401);
    assert_eq!(state(3), "failed");
    let (code, _) = request(port, "POST", &format!("/run/3/retry?token={TOKEN}"));
    assert_eq!(code, 303);
    assert_eq!(state(3), "pending");
    assert_eq!(request(port, "POST", "/campaign/other/cancel").0, 401);
    let (code, _) = request(
        port,
        "POST",
        &format!("/campaign/other/cancel?token={TOKEN}"),
    );
    assert_eq!(code, 303);
    let cancelled: i64 = raw
        .query_row(
            "SELECT count(*) FROM jobs WHERE campaign = 'other' AND state = 'cancelled'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(cancelled, 8);
    // Cancelled jobs are not claimed; `resume --retry-cancelled` brings them back.
    let status = run(&["status", "--db", db.to_str().unwrap(), "--json"]);
    let listed: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(listed[1]["cancelled"], 8);
    let mut store = aor_campaign::store::Store::open(&db).unwrap();
    assert_eq!(store.retry_cancelled(Some("other")).unwrap(), 8);
}
