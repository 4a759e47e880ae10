//! Against a real single-node Slurm that `tests/slurm/start.sh` installs (Debian packages)
//! and starts from nothing: the tiny campaign submitted as a job array reports the same
//! statistics as the local pool (timing aside); an array cancelled halfway is finished by
//! `resume --executor slurm`, which submits only the jobs without a result, and every
//! job is done exactly once. A task told to stop as at its time limit (SIGUSR1 to the batch
//! shell; `--ignored`: a real 1-minute limit) leaves its running job's checkpoint and an
//! `interrupted` result, and `resume --executor slurm` goes on from the checkpoint to the
//! local run's result. Where Slurm cannot be installed or started a test says
//! "SLURM [CHECKPOINT |TIME LIMIT ]TEST SKIPPED: <why>" (and "... RAN: ..." when it ran),
//! on the terminal and as a line of the file `$AOR_SLURM_VERDICT` when set (`.ci/run`
//! prints it).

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

/// Says on the terminal (past the test harness's capture) and in `$AOR_SLURM_VERDICT`
/// (one line per test, appended: `.ci/run` removes the file before the tests).
fn verdict(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
    if let Some(path) = std::env::var_os("AOR_SLURM_VERDICT") {
        let _ = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .and_then(|mut f| writeln!(f, "{line}"));
    }
}

/// One test at a time on this machine uses (and stops) the test's Slurm: the tests of this
/// file, and other runs of them. Held until dropped.
fn one_at_a_time() -> std::fs::File {
    let lock =
        std::fs::File::create(std::env::temp_dir().join("aor-campaign-slurm-test.lock")).unwrap();
    lock.lock().unwrap();
    lock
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
    let _lock = one_at_a_time();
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
    // scancel's SIGTERM stopped the running tasks' jobs with a checkpoint: each of those
    // was started twice (interrupted, then finished), every other once.
    assert!(
        rows.iter()
            .all(|r| r.state == "done" && (1..=2).contains(&r.attempts))
    );
    assert_eq!(
        rows.iter().filter(|r| r.attempts == 2).count(),
        count_files(&cut_dir.join("collected/interrupted"))
    );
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

/// A campaign of one plane-strain job (the tiny fixture's settings, with `n_part` grains
/// and at least `repose_min_s` of simulated repose).
fn one_job(name: &str, n_part: u32, repose_min_s: f64) -> String {
    serde_json::json!({
        "name": name,
        "description": "Test fixture: one plane-strain job, long enough to be stopped running.",
        "base": {
            "device": "plane-strain",
            "rho": 10000,
            "n_part": n_part,
            "wall_speed_factor": 100,
            "stop": {
                "generation_min_time_s": 0.1,
                "repose_min_time_s": repose_min_s,
                "repose_max_time_s": (1.5 * repose_min_s).max(10.0),
            }
        },
        "vary": [],
        "seeds": 1
    })
    .to_string()
}

/// A started Slurm, a folder, the one-job campaign file in it and the job's result run
/// here without a stop (the reference).
struct OneJob {
    slurm: Slurm,
    dir: PathBuf,
    file: String,
    reference: Value,
}

/// `None` (with the verdict "SLURM <label> TEST SKIPPED") where Slurm cannot start.
fn one_job_setup(label: &str, name: &str, repose_min_s: f64) -> Option<OneJob> {
    let slurm = match start() {
        Ok(s) => s,
        Err(why) => {
            verdict(&format!("SLURM {label} TEST SKIPPED: {why}"));
            return None;
        }
    };
    let dir = temp_dir(&format!("slurm-{name}"));
    let file = write_campaign(
        &dir,
        &format!("{name}.json"),
        &one_job(name, 600, repose_min_s),
    );
    let file = file.to_str().unwrap().to_string();
    let local = own_db(&dir, "local");
    aor(&slurm, &["submit", &file, "--db", &local, "--workers", "1"]);
    let reference = only_result(&slurm, &local);
    Some(OneJob {
        slurm,
        dir,
        file,
        reference,
    })
}

/// A database in a folder of its own under `dir`.
fn own_db(dir: &Path, name: &str) -> String {
    std::fs::create_dir_all(dir.join(name)).unwrap();
    dir.join(name).join("aor.sqlite").display().to_string()
}

/// What an exported row has besides the result's own machine fields
/// (`RunResult::MACHINE_FIELDS`): the generated total wall time and when it was recorded.
const EXPORT_BOOKKEEPING: [&str; 2] = ["wall_s_total", "recorded_at"];

/// The stored result of the database's only job, which is done.
fn only_result(slurm: &Slurm, db: &str) -> Value {
    let rows: Value = serde_json::from_str(&stdout(&aor(
        slurm,
        &["export", "--db", db, "--format", "json"],
    )))
    .unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(rows[0]["state"], "done", "{}", rows[0]);
    rows[0]["result"].clone()
}

/// `result` without its bookkeeping fields.
fn physics(result: &Value) -> Value {
    let mut r = result.clone();
    let fields = r.as_object_mut().unwrap();
    for f in aor_campaign::run::result::MACHINE_FIELDS
        .iter()
        .chain(&EXPORT_BOOKKEEPING)
    {
        fields.remove(*f);
    }
    r
}

/// Where `physics` of two results differ, field by field (empty when they agree).
fn differences(a: &Value, b: &Value) -> Vec<String> {
    let (a, b) = (physics(a), physics(b));
    let (a, b) = (a.as_object().unwrap(), b.as_object().unwrap());
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k}: {:?} (reference) vs {:?}", a.get(k), b.get(k)))
        .collect()
}

/// The Slurm state of the array's tasks (`RUNNING`, `PENDING`, ...), "" once gone.
fn task_state(slurm: &Slurm, array: &str) -> String {
    let out = Command::new("squeue")
        .args(["-h", "-j", array, "-o", "%T"])
        .env("SLURM_CONF", &slurm.conf)
        .output()
        .unwrap();
    stdout(&out).trim().to_string()
}

/// The checkpoint files (`*.ckpt`) in `dir`.
fn checkpoints(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |d| {
        d.filter_map(|e| e.ok())
            .filter(|e| e.path().extension().is_some_and(|x| x == "ckpt"))
            .count()
    })
}

/// After a task of the one-job campaign stopped with a checkpoint, for the `nth` time
/// (from 1): the job is `interrupted`, its result file went to `collected/interrupted/`
/// (as `<key>.json`, then `<key>.json.1`, ...), its checkpoint is kept; the run step of
/// that checkpoint, and the phase it stopped in.
fn assert_interrupted(
    slurm: &Slurm,
    db: &str,
    work: &Path,
    array: &str,
    nth: usize,
) -> (u64, String) {
    let s = status(slurm, db);
    assert_eq!(
        (
            s["interrupted"].as_u64(),
            s["done"].as_u64(),
            s["failed"].as_u64()
        ),
        (Some(1), Some(0), Some(0)),
        "{s}"
    );
    let progress = s["progress"].as_array().expect("a progress list");
    assert_eq!(progress.len(), 1, "{s}");
    assert_eq!(progress[0]["state"], "interrupted", "{s}");
    let record = &progress[0]["record"];
    assert_eq!(record["state"], "interrupted", "{s}");
    let steps = record["checkpoint_steps"].as_u64().expect("a checkpoint");
    assert!(steps > 0, "{s}");
    let key = progress[0]["key"].as_str().unwrap();
    let dir = work.join("collected/interrupted");
    assert_eq!(count_files(&dir), nth);
    let file = match nth {
        1 => dir.join(format!("{key}.json")),
        n => dir.join(format!("{key}.json.{}", n - 1)),
    };
    let f: Value = serde_json::from_str(
        &std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display())),
    )
    .unwrap();
    assert_eq!(
        (&f["status"], &f["slurm_array_id"]),
        (&Value::from("interrupted"), &Value::from(array)),
        "{f}"
    );
    assert!(f["error"].as_str().is_some_and(|e| !e.is_empty()), "{f}");
    assert!(f["result"].is_null(), "{f}");
    assert_eq!(count_files(&work.join("results")), 0);
    assert_eq!(checkpoints(&work.join("checkpoints")), 1);
    let log = std::fs::read_to_string(work.join(format!("logs/{array}_0.out"))).unwrap();
    assert!(log.contains("SIGUSR1"), "{log}");
    (steps, record["phase"].as_str().unwrap_or("?").to_string())
}

/// After the last task: the job is done once, with no checkpoint or progress record left,
/// and its result is the local reference's, save the bookkeeping; it went on from the
/// checkpoints at `resumed` (run steps).
fn assert_resumed(slurm: &Slurm, db: &str, work: &Path, reference: &Value, resumed: &[u64]) {
    let s = status(slurm, db);
    assert_eq!(
        (
            s["done"].as_u64(),
            s["interrupted"].as_u64(),
            s["failed"].as_u64(),
            s["pending"].as_u64()
        ),
        (Some(1), Some(0), Some(0), Some(0)),
        "{s}"
    );
    assert_eq!(checkpoints(&work.join("checkpoints")), 0);
    assert_eq!(count_files(&work.join("progress")), 0);
    let result = only_result(slurm, db);
    let diff = differences(reference, &result);
    assert!(
        diff.is_empty(),
        "the resumed job's result differs from the local run's:\n{}",
        diff.join("\n")
    );
    let from: Vec<u64> = serde_json::from_value(result["resumed_from_steps"].clone()).unwrap();
    assert_eq!(from, resumed, "{result}");
    assert!(from.iter().all(|&s| s > 0));
}

#[test]
fn a_slurm_task_told_to_stop_leaves_a_checkpoint_that_resume_goes_on_from() {
    let _lock = one_at_a_time();
    let t0 = Instant::now();
    // About 5 s here (2 s of generation, 3 s of collapse); more under Slurm with a
    // checkpoint every 0.2 s.
    let Some(OneJob {
        slurm,
        dir,
        file,
        reference,
    }) = one_job_setup("CHECKPOINT", "long", 0.1)
    else {
        return;
    };
    let file = file.as_str();
    let db = |name: &str| own_db(&dir, name);
    assert_eq!(reference["resumed_from_steps"], serde_json::json!([]));
    let generation_s = reference["wall_s_generation"].as_f64().unwrap();
    let collapse_s = reference["wall_s_collapse"].as_f64().unwrap();

    let cluster = db("slurm");
    let work = dir.join("slurm/long.work");
    let out = aor(
        &slurm,
        &[
            "submit",
            file,
            "--db",
            &cluster,
            "--executor",
            "slurm",
            "--checkpoint-interval",
            "0.2",
        ],
    );
    let first = stdout(&out).trim().to_string();
    let sbatch = std::fs::read_to_string(work.join("submit-1.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --signal=B:USR1@180"), "{sbatch}");
    assert!(sbatch.contains("--checkpoint-interval 0.2"), "{sbatch}");
    let t = Instant::now();
    while !(task_state(&slurm, &first) == "RUNNING" && checkpoints(&work.join("checkpoints")) == 1)
    {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "no running task with a checkpoint after 60 s: {:?}",
            task_state(&slurm, &first)
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // Into the collapse, most likely (either phase will do), then what Slurm sends before
    // the time limit: SIGUSR1 to the batch shell, which is the worker.
    std::thread::sleep(Duration::from_secs_f64(generation_s + 0.2 * collapse_s));
    let cancel = Command::new("scancel")
        .args(["--signal=USR1", "--batch", &format!("{first}_0")])
        .env("SLURM_CONF", &slurm.conf)
        .status()
        .unwrap();
    assert!(cancel.success());
    wait_for(&slurm, &first);
    let (steps, phase) = assert_interrupted(&slurm, &cluster, &work, &first, 1);

    let out = aor(
        &slurm,
        &[
            "resume",
            "--db",
            &cluster,
            "--executor",
            "slurm",
            "--checkpoint-interval",
            "0.2",
        ],
    );
    let second = stdout(&out).trim().to_string();
    assert_ne!(second, first);
    assert!(
        stderr(&out).contains(&format!("submitted Slurm array {second}: 1 job(s)")),
        "{}",
        stderr(&out)
    );
    wait_for(&slurm, &second);
    assert_resumed(&slurm, &cluster, &work, &reference, &[steps]);
    assert_eq!(
        status(&slurm, &cluster)["slurm"]["arrays"],
        serde_json::json!([first, second])
    );
    drop(slurm);
    verdict(&format!(
        "SLURM CHECKPOINT TEST RAN: array {first} told to stop (SIGUSR1) in the {phase} at run step \
         {steps}, resumed as array {second}: the same result as the local run; {:.0} s in all",
        t0.elapsed().as_secs_f64()
    ));
}

// A real time limit, which takes about four minutes (a job of over a minute, run here
// and under Slurm); not run by default:
//     cargo test --release --test slurm_array -- --ignored
#[test]
#[ignore = "takes minutes: a job of over a minute, stopped by Slurm's time limit"]
fn a_slurm_task_at_its_time_limit_leaves_a_checkpoint_that_resume_goes_on_from() {
    let _lock = one_at_a_time();
    let t0 = Instant::now();
    // About 75 s here: 2 s of generation, 40 s of simulated repose.
    let Some(OneJob {
        slurm,
        dir,
        file,
        reference,
    }) = one_job_setup("TIME LIMIT", "limit", 40.0)
    else {
        return;
    };
    let file = file.as_str();
    let db = |name: &str| own_db(&dir, name);
    let run_s = reference["wall_s_total"].as_f64().unwrap();
    assert!(
        run_s > 60.0,
        "the job must outlast the time limit: {run_s} s"
    );

    // Slurm's shortest limit, and its warning 30 s before; no checkpoint but the one the
    // warning asks for. Each task gets up to 30 s: resumed with the same limit until done.
    let limit = [
        "--executor",
        "slurm",
        "--time",
        "00:01:00",
        "--signal-before",
        "30",
        "--checkpoint-interval",
        "0",
    ];
    let cluster = db("slurm");
    let work = dir.join("slurm/limit.work");
    let out = aor(
        &slurm,
        &[&["submit", file, "--db", &cluster][..], &limit[..]].concat(),
    );
    let mut array = stdout(&out).trim().to_string();
    let sbatch = std::fs::read_to_string(work.join("submit-1.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --time=00:01:00"), "{sbatch}");
    assert!(sbatch.contains("#SBATCH --signal=B:USR1@30"), "{sbatch}");
    let mut arrays = vec![];
    let mut stops = vec![];
    loop {
        arrays.push(array.clone());
        wait_for(&slurm, &array);
        if status(&slurm, &cluster)["done"].as_u64() == Some(1) {
            break;
        }
        let (steps, _) = assert_interrupted(&slurm, &cluster, &work, &array, stops.len() + 1);
        assert!(
            stops.last().is_none_or(|&s| s < steps),
            "{stops:?}, {steps}"
        );
        stops.push(steps);
        assert!(stops.len() <= 8, "not done after {} tasks", stops.len());
        let out = aor(
            &slurm,
            &[&["resume", "--db", &cluster][..], &limit[..]].concat(),
        );
        array = stdout(&out).trim().to_string();
    }
    assert!(!stops.is_empty(), "the first task ran to its end");
    assert_resumed(&slurm, &cluster, &work, &reference, &stops);
    assert_eq!(
        status(&slurm, &cluster)["slurm"]["arrays"],
        serde_json::json!(arrays)
    );
    drop(slurm);
    verdict(&format!(
        "SLURM TIME LIMIT TEST RAN: a job of {run_s:.0} s under a 1-minute limit, stopped at run \
         steps {stops:?}, finished by array {array}: the same result as the local run; {:.0} s in all",
        t0.elapsed().as_secs_f64()
    ));
}

/// A calibration's rounds through Slurm, one array a round (and one for the validation),
/// reach the answer of the same calibration on the local pool.
#[test]
fn a_calibration_runs_one_slurm_array_per_round_to_the_local_answer() {
    let _lock = one_at_a_time();
    let slurm = match start() {
        Ok(s) => s,
        Err(why) => {
            verdict(&format!("SLURM CALIBRATION TEST SKIPPED: {why}"));
            return;
        }
    };
    let t0 = Instant::now();
    let dir = temp_dir("slurm-calibrate");
    let file = write_campaign(&dir, "tiny-cal.json", campaign_support::TINY_CALIBRATION);
    let file = file.to_str().unwrap();
    let local = own_db(&dir, "local");
    let reference: Value = serde_json::from_str(&stdout(&aor(
        &slurm,
        &[
            "calibrate",
            file,
            "--db",
            &local,
            "--workers",
            "2",
            "--format",
            "json",
        ],
    )))
    .unwrap();
    let cluster = own_db(&dir, "cluster");
    let out = aor(
        &slurm,
        &[
            "calibrate",
            file,
            "--db",
            &cluster,
            "--executor",
            "slurm",
            "--poll-interval",
            "1",
            "--format",
            "json",
        ],
    );
    let answer: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(answer, reference, "{}", stderr(&out));
    let rounds = answer["rounds"].as_array().unwrap().len() as i64;
    let conn = rusqlite::Connection::open(&cluster).unwrap();
    let arrays: i64 = conn
        .query_row("SELECT count(*) FROM slurm_arrays", [], |r| r.get(0))
        .unwrap();
    assert_eq!(arrays, rounds + 1, "one array per round and the validation");
    verdict(&format!(
        "SLURM CALIBRATION TEST RAN: {rounds} rounds and the validation as {arrays} arrays, the local answer, in {:.0} s",
        t0.elapsed().as_secs_f64()
    ));
}
