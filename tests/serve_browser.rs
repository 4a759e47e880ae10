//! `aor-campaign serve` in a real browser: headless Chromium (Debian's `chromium`, which the
//! test installs with apt-get when it is missing and the test runs as root) loads the
//! campaign page of a campaign that is still running, twice a few seconds apart: the count
//! of done runs (`#run-count`'s `data-runs`) grows between the loads, the charts are inline
//! `<svg>`s inside `<figure>`s, a screenshot of the page is a real picture, and a request
//! without the token (or with a wrong one) gets 401. The browser opens the URL with the
//! token as `serve` prints it, is redirected to the page without it (the token now in its
//! cookie), and the page it shows carries the token in no link or form. Where Chromium cannot be installed or
//! started the test says "BROWSER TEST SKIPPED: <why>" (and "BROWSER TEST RAN: ..." when it
//! ran), on the terminal and as a line of the file `$AOR_BROWSER_VERDICT` when set.

mod campaign_support;
mod debian_support;
mod serve_support;

use campaign_support::{TINY, binary, temp_dir, write_campaign};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";
const TOKEN: &str = "browser-test-token-0123456789";
/// 100 jobs of a few tenths of a second each on one worker: half a minute or more of
/// campaign, still running when the test is done with it (and kills it).
const SEEDS: u64 = 25;

/// Says on the terminal and in `$AOR_BROWSER_VERDICT` (one line, appended).
fn verdict(line: &str) {
    debian_support::verdict("AOR_BROWSER_VERDICT", line);
}

/// The child processes of the test (`submit`, `serve`), killed and reaped when dropped,
/// panics included.
#[derive(Default)]
struct Children(Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// What `chromium --version` says, when it runs.
fn chromium_version() -> Option<String> {
    let out = Command::new(CHROMIUM)
        .arg("--version")
        .stderr(Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())?;
    let text = String::from_utf8_lossy(&out.stdout);
    // Debian's wrapper script may print more after the version on the same line.
    let version = text.lines().next()?.split(" built on").next()?.trim();
    Some(version.to_string())
}

/// Chromium, installed with apt-get when missing (as root: `install`, and `update` then
/// `install` again only when the first install fails): its version, or the reason when it
/// cannot be had.
fn chromium() -> Result<String, String> {
    if let Some(version) = chromium_version() {
        return Ok(version);
    }
    if Path::new(CHROMIUM).exists() {
        return Err(format!("{CHROMIUM} is there but `--version` fails"));
    }
    debian_support::apt_install("chromium")?;
    chromium_version().ok_or(format!(
        "chromium installed but `{CHROMIUM} --version` fails"
    ))
}

/// Headless Chromium with `args` then `url`, a profile of its own under `dir`; its stdout.
/// Killed after 60 s.
fn headless(dir: &Path, args: &[&str], url: &str) -> String {
    let profile = dir.join("chromium-profile");
    let out_file = dir.join("chromium.out");
    let err_file = dir.join("chromium.err");
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--no-default-browser-check",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_file).unwrap())
        .stderr(std::fs::File::create(&err_file).unwrap())
        .spawn()
        .expect("chromium starts");
    let t = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium {args:?} still running after 60 s: {}",
                std::fs::read_to_string(&err_file).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(
        status.success(),
        "chromium {args:?}: {status}: {}",
        std::fs::read_to_string(&err_file).unwrap_or_default()
    );
    std::fs::read_to_string(&out_file).unwrap()
}

/// The `<figure>` elements of the page that hold an inline `<svg>`, and all of them.
fn figures_with_svg(page: &str) -> (usize, usize) {
    let figures: Vec<&str> = page
        .split("<figure")
        .skip(1)
        .map(|f| f.split("</figure>").next().unwrap())
        .collect();
    (
        figures.iter().filter(|f| f.contains("<svg")).count(),
        figures.len(),
    )
}

/// The tiny campaign with `SEEDS` seeds, which makes it long enough to watch.
fn longer_tiny() -> String {
    let mut c: serde_json::Value = serde_json::from_str(TINY).unwrap();
    c["seeds"] = SEEDS.into();
    c.to_string()
}

#[test]
fn the_campaign_page_in_headless_chromium_counts_runs_as_they_finish_and_shows_its_charts() {
    let t_install = Instant::now();
    let version = match chromium() {
        Ok(v) => v,
        Err(why) => {
            verdict(&format!("BROWSER TEST SKIPPED: {why}"));
            return;
        }
    };
    let install_s = t_install.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let dir = temp_dir("serve-browser");
    let file = write_campaign(&dir, "tiny.json", &longer_tiny());
    let db_path = dir.join("aor.sqlite");
    let db = db_path.to_str().unwrap();
    let mut children = Children::default();

    let submit = binary()
        .args([
            "submit",
            file.to_str().unwrap(),
            "--db",
            db,
            "--workers",
            "1",
        ])
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(dir.join("submit.out")).unwrap())
        .stderr(std::fs::File::create(dir.join("submit.err")).unwrap())
        .spawn()
        .expect("the binary starts");
    children.0.push(submit);
    let submit_err = || std::fs::read_to_string(dir.join("submit.err")).unwrap_or_default();
    // `serve` wants the database there; started once `submit` has registered the campaign
    // (its schema is then in place: no two first opens at once).
    let t = Instant::now();
    while !(db_path.exists() && submit_err().contains("campaign tiny: ")) {
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "the campaign is not registered after 20 s: {}",
            submit_err()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let server = serve_support::serve(binary(), Path::new(db), TOKEN, &dir.join("serve.err"));
    let port = server.port;
    let page = format!("/campaign/tiny?token={TOKEN}");
    let url = format!("http://127.0.0.1:{port}{page}");

    // Without the token, or with a wrong one: 401, for every page.
    for path in [
        "/",
        "/campaign/tiny",
        "/run/1",
        "/?token=wrong-token-0123456789",
    ] {
        let (code, body) = serve_support::request(port, "GET", path);
        assert_eq!(code, 401, "{path}: {body}");
    }

    // At least one run done (the plain HTTP page says so), then the browser.
    let cookie = serve_support::token_cookie(port, TOKEN);
    let t = Instant::now();
    loop {
        let a = serve_support::request_with(port, "GET", "/campaign/tiny", &[("Cookie", &cookie)]);
        let (code, body) = (a.code, a.body);
        if code == 200 && serve_support::run_count(&body) >= 1 {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "no run done after 30 s ({code}): {}",
            submit_err()
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    let first_done_s = t0.elapsed().as_secs_f64();
    let total = 4 * SEEDS;
    let first = headless(&dir, &["--dump-dom"], &url);
    let n1 = serve_support::run_count(&first);
    assert!(
        (1..total).contains(&n1),
        "the first load should find the campaign running: {n1} of {total} runs done"
    );
    let (with_svg, figures) = figures_with_svg(&first);
    assert!(
        with_svg >= 2 && with_svg == figures,
        "{with_svg} of {figures} <figure>s hold an <svg> (the charts)"
    );
    assert!(first.contains("id=\"report\""), "no #report table");
    assert!(first.contains("id=\"runs\""), "no #runs table");
    assert!(
        !first.contains("token="),
        "after the redirect no link or form carries the token"
    );
    assert!(first.contains("href=\"/run/"), "the runs' links are there");

    std::thread::sleep(Duration::from_secs(4));
    let second = headless(&dir, &["--dump-dom"], &url);
    let n2 = serve_support::run_count(&second);
    assert!(
        n2 > n1,
        "the done runs should grow between the two loads: {n1}, then {n2}"
    );

    let shot = dir.join("campaign.png");
    headless(
        &dir,
        &[
            "--hide-scrollbars",
            "--window-size=1400,2400",
            &format!("--screenshot={}", shot.display()),
        ],
        &url,
    );
    let bytes = std::fs::metadata(&shot)
        .unwrap_or_else(|e| panic!("no screenshot at {}: {e}", shot.display()))
        .len();
    assert!(bytes > 20_000, "the screenshot has only {bytes} bytes");
    let picture = image::open(&shot)
        .expect("the screenshot is a PNG")
        .to_rgb8();
    assert_eq!(picture.dimensions(), (1400, 2400));
    let colours: std::collections::HashSet<[u8; 3]> = picture.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 16,
        "the screenshot has only {} colours",
        colours.len()
    );
    let still_running = n2 < total;
    drop(server);
    drop(children);
    verdict(&format!(
        "BROWSER TEST RAN: {}{}; a run done after {first_done_s:.1} s; the campaign \
         page in headless chromium counted {n1} then {n2} of {total} runs done{}, {with_svg} \
         charts as <svg> in <figure>, the token redirected into a cookie and in no link; screenshot 1400x2400, {} kB, {} colours; 401 without the \
         token; {:.0} s in all",
        version,
        if install_s > 5.0 {
            format!(" (installed in {install_s:.0} s)")
        } else {
            String::new()
        },
        if still_running { "" } else { " (finished)" },
        bytes / 1000,
        colours.len(),
        t0.elapsed().as_secs_f64()
    ));
}
