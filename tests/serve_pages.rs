//! The status page's handlers against the real binary: every page of a finished fixture
//! campaign renders, the token is required, the export links give what `export` gives, a
//! database being written by a running `submit` is read without an error or a lock, and the
//! two controls (retry a failed job, cancel pending jobs) write only with the token and only
//! from the page itself; the token becomes a cookie after the first visit, and every answer
//! forbids framing.

mod campaign_support;
mod serve_support;

use campaign_support::{TINY, binary, run, stderr, stdout, temp_dir, write_campaign};
use serve_support::{Server, request, request_with, run_count, token_cookie};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

const TOKEN: &str = "test-token-0123456789";

fn serve(db: &Path) -> Server {
    serve_support::serve(binary(), db, TOKEN, &db.with_file_name("serve.err"))
}

/// A GET as the browser sends it after the first visit: with the cookie.
fn get(port: u16, path: &str) -> (u16, String) {
    let cookie = token_cookie(port, TOKEN);
    let a = request_with(port, "GET", path, &[("Cookie", &cookie)]);
    (a.code, a.body)
}

/// A POST of the page's own form: the cookie, and the page's origin.
fn post(port: u16, path: &str) -> u16 {
    let cookie = token_cookie(port, TOKEN);
    let origin = format!("http://127.0.0.1:{port}");
    request_with(
        port,
        "POST",
        path,
        &[("Cookie", &cookie), ("Origin", &origin)],
    )
    .code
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
    assert!(home.contains(r#"href="/campaign/tiny""#), "{home}");
    assert!(
        !home.contains("token="),
        "no link carries the token: {home}"
    );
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
    assert_eq!(post(port, "/run/3/retry"), 303);
    assert_eq!(state(3), "pending");
    assert_eq!(request(port, "POST", "/campaign/other/cancel").0, 401);
    assert_eq!(post(port, "/campaign/other/cancel"), 303);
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

/// The headers every answer carries.
fn assert_protected(a: &serve_support::Answer, what: &str) {
    assert_eq!(a.header("x-frame-options"), Some("DENY"), "{what}");
    assert_eq!(
        a.header("content-security-policy"),
        Some("frame-ancestors 'none'"),
        "{what}"
    );
    assert_eq!(
        a.header("x-content-type-options"),
        Some("nosniff"),
        "{what}"
    );
    assert_eq!(a.header("referrer-policy"), Some("same-origin"), "{what}");
}

#[test]
fn the_token_becomes_a_cookie_and_every_answer_forbids_framing() {
    let dir = temp_dir("serve-cookie");
    let db = submit_done(&dir, TINY);
    let server = serve(&db);
    let port = server.port;
    // The first visit: a cookie named after the port, and the same URL without the token.
    let first = request_with(port, "GET", &format!("/campaign/tiny?token={TOKEN}"), &[]);
    assert_eq!(first.code, 303, "{}", first.body);
    assert_eq!(first.header("location"), Some("/campaign/tiny"));
    let set = first.header("set-cookie").unwrap();
    assert!(
        set.starts_with(&format!("aor_token_{port}=")),
        "the cookie's name carries the port: {set}"
    );
    for attribute in ["HttpOnly", "SameSite=Strict", "Path=/"] {
        assert!(set.contains(attribute), "{attribute} in {set}");
    }
    assert_protected(&first, "the redirect");
    let cookie = set.split(';').next().unwrap();
    let page = request_with(port, "GET", "/campaign/tiny", &[("Cookie", cookie)]);
    assert_eq!(page.code, 200);
    assert!(
        !page.body.contains("token="),
        "no link or form carries the token"
    );
    assert_protected(&page, "a page");
    // The cookie of another port's server is not this one's.
    let elsewhere = cookie.replace(&format!("aor_token_{port}"), "aor_token_1");
    let other = request_with(port, "GET", "/", &[("Cookie", &elsewhere)]);
    assert_eq!(other.code, 401);
    assert_protected(&other, "a refusal");
    let missing = request_with(port, "GET", "/run/999", &[("Cookie", cookie)]);
    assert_eq!(missing.code, 404);
    assert_protected(&missing, "a missing page");
    // A script: the token in a header, no redirect.
    let bearer = format!("Bearer {TOKEN}");
    let script = request_with(port, "GET", "/", &[("Authorization", &bearer)]);
    assert_eq!(script.code, 200);
    assert_protected(&script, "a script's page");
}

#[test]
fn a_control_from_another_site_is_refused_and_one_from_the_page_works() {
    let dir = temp_dir("serve-origin");
    let db = submit_done(&dir, TINY);
    let raw = rusqlite::Connection::open(&db).unwrap();
    raw.execute("UPDATE jobs SET state = 'failed' WHERE id = 3", [])
        .unwrap();
    let state = || -> String {
        raw.query_row("SELECT state FROM jobs WHERE id = 3", [], |r| r.get(0))
            .unwrap()
    };
    let server = serve(&db);
    let port = server.port;
    let cookie = token_cookie(port, TOKEN);
    let bearer = format!("Bearer {TOKEN}");
    let with_token = format!("/run/3/retry?token={TOKEN}");
    let refused: [(&str, Vec<(&str, &str)>); 5] = [
        (
            "a cross-site form with the cookie",
            vec![("Cookie", &cookie), ("Origin", "http://evil.example")],
        ),
        (
            "a cross-site request with the token in the URL",
            vec![("Origin", "http://evil.example")],
        ),
        (
            "another port of this host",
            vec![("Cookie", &cookie), ("Origin", "http://127.0.0.1:1")],
        ),
        (
            "a cross-site Referer",
            vec![("Cookie", &cookie), ("Referer", "http://evil.example/x")],
        ),
        (
            "the cookie without Origin or Referer",
            vec![("Cookie", &cookie)],
        ),
    ];
    for (what, headers) in &refused {
        let path = if what.contains("URL") {
            with_token.as_str()
        } else {
            "/run/3/retry"
        };
        let a = request_with(port, "POST", path, headers);
        assert_eq!(a.code, 403, "{what}: {}", a.body);
        assert_protected(&a, what);
        assert_eq!(state(), "failed", "{what} changed nothing");
    }
    let a = request_with(
        port,
        "POST",
        "/run/3/retry",
        &[("Cookie", &cookie), ("Origin", "http://evil.example")],
    );
    assert!(a.body.contains("evil.example"), "{}", a.body);
    // Behind `ssh -L 9999:...`, the browser's Host and Origin name its own port.
    let a = request_with(
        port,
        "POST",
        "/run/3/retry",
        &[
            ("Host", "localhost:9999"),
            ("Origin", "http://localhost:9999"),
            ("Cookie", &cookie.replace(&port.to_string(), "9999")),
        ],
    );
    assert_eq!(a.code, 303, "{}", a.body);
    assert_eq!(a.header("location"), Some("/run/3"));
    assert_eq!(state(), "pending");
    // A script without Origin: the token in the Authorization header.
    raw.execute("UPDATE jobs SET state = 'failed' WHERE id = 3", [])
        .unwrap();
    let a = request_with(port, "POST", "/run/3/retry", &[("Authorization", &bearer)]);
    assert_eq!(a.code, 303, "{}", a.body);
    assert_eq!(state(), "pending");
    // The page's own Referer will do when a browser sends no Origin.
    raw.execute("UPDATE jobs SET state = 'failed' WHERE id = 3", [])
        .unwrap();
    let referer = format!("http://127.0.0.1:{port}/run/3");
    let a = request_with(
        port,
        "POST",
        "/run/3/retry",
        &[("Cookie", &cookie), ("Referer", &referer)],
    );
    assert_eq!(a.code, 303, "{}", a.body);
    assert_eq!(state(), "pending");
}

#[test]
fn a_control_aimed_at_nothing_answers_404() {
    let dir = temp_dir("serve-404");
    let db = submit_done(&dir, TINY);
    let server = serve(&db);
    let port = server.port;
    assert_eq!(post(port, "/run/999/retry"), 404);
    assert_eq!(post(port, "/campaign/nope/cancel"), 404);
    assert_eq!(post(port, "/run/1/retry"), 303, "a job that exists");
}

#[test]
fn a_token_with_url_characters_works_from_the_printed_url() {
    let dir = temp_dir("serve-odd-token");
    let db = submit_done(&dir, TINY);
    let token = "a&b+c d%e=f-0123456789";
    let server = serve_support::serve(binary(), &db, token, &dir.join("serve.err"));
    let port = server.port;
    // `serve` printed the token percent-encoded (checked by `serve_support::serve`).
    let cookie = token_cookie(port, token);
    let a = request_with(port, "GET", "/campaign/tiny", &[("Cookie", &cookie)]);
    assert_eq!(a.code, 200, "{}", a.body);
    let bearer = format!("Bearer {token}");
    assert_eq!(
        request_with(port, "GET", "/", &[("Authorization", &bearer)]).code,
        200
    );
    assert_eq!(request(port, "GET", "/?token=a&b+c").0, 401);
}

#[test]
fn serve_help_says_the_database_must_exist() {
    let out = run(&["serve", "--help"]);
    let help = stdout(&out);
    assert!(help.contains("it must exist"), "{help}");
    assert!(!help.contains("created if missing"), "{help}");
    let dir = temp_dir("serve-missing");
    let db = dir.join("none.sqlite");
    let out = run(&["serve", "--db", db.to_str().unwrap(), "--port", "0"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("no database at"), "{}", stderr(&out));
    assert!(!db.exists());
}
