//! The Slurm executor's file side, without Slurm: `worker` runs an array task's jobs from
//! the task list and leaves one result file each; `collect` records them once, skips
//! files for unknown or already-recorded jobs, quarantines unreadable ones with the
//! reason, and leaves temporary files alone.

mod campaign_support;

use aor_campaign::campaign::expand;
use aor_campaign::campaign::slurm::{Manifest, manifest};
use aor_campaign::campaign::work_dir::WorkDir;
use aor_campaign::run::{Job, run_job};
use aor_campaign::store::Store;
use campaign_support::{TINY, run, stderr, stdout, temp_dir};
use std::path::Path;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn worker_files_are_collected_once_and_bad_files_are_set_aside() {
    let dir = temp_dir("slurm-collect");
    let db = dir.join("aor.sqlite");
    let db_arg = db.to_str().unwrap();
    let campaign = expand("tiny.json", TINY).unwrap();
    let mut store = Store::open(&db).unwrap();
    store
        .register(&campaign.registration(), "tiny.json")
        .unwrap();
    let work = WorkDir::for_campaign(&db, "tiny");
    assert_eq!(work.root, dir.join("tiny.work"));
    work.create().unwrap();
    let keys: Vec<String> = campaign.jobs.iter().map(|j| j.key.clone()).collect();
    // Jobs 0 and 1 have their job files; job 2's is missing (its run fails).
    for j in &campaign.jobs[..2] {
        std::fs::write(work.job_file(&j.key), &j.job_json).unwrap();
    }
    let manifest_path = work.manifest(1);
    Manifest {
        format: manifest::FORMAT.into(),
        campaign: "tiny".into(),
        submission: 1,
        jobs_dir: work.jobs(),
        results_dir: work.results(),
        collected_dir: work.collected(),
        cache_dir: dir.join(".aor-cache"),
        tasks: vec![
            vec![keys[0].clone()],
            vec![keys[1].clone(), keys[2].clone()],
        ],
    }
    .write(&manifest_path)
    .unwrap();
    let m = manifest_path.to_str().unwrap();
    let t0 = run(&["worker", "--manifest", m, "--task", "0"]);
    assert!(t0.status.success(), "{}", stderr(&t0));
    let t1 = run(&["worker", "--manifest", m, "--task", "1"]);
    assert!(!t1.status.success(), "a failed job fails the task");
    assert!(
        stderr(&t1).contains("cannot read the job file"),
        "{}",
        stderr(&t1)
    );
    let bad_task = run(&["worker", "--manifest", m, "--task", "2"]);
    assert!(stderr(&bad_task).contains("no task 2 (it lists 2 task(s))"));
    let mut expected: Vec<String> = keys[..3].iter().map(|k| format!("{k}.json")).collect();
    expected.sort();
    assert_eq!(names(&work.results()), expected);
    // The worker never touched the database.
    assert_eq!(store.counts("tiny").unwrap().pending, 8);

    // A temporary file (a worker still writing) and a corrupt file.
    std::fs::write(
        work.results().join(format!(".{}.json.tmp-x-1", keys[3])),
        "{",
    )
    .unwrap();
    std::fs::write(
        work.results().join("broken.json"),
        "{\"format\": \"aor-campa",
    )
    .unwrap();
    let out = run(&["collect", "--db", db_arg]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("collected 3 result file(s): 2 done, 1 failed; 0 skipped, 1 quarantined"),
        "{text}"
    );
    assert!(text.contains("quarantined") && text.contains("broken.json: not a result file"));
    assert_eq!(
        names(&work.quarantine()),
        ["broken.json", "broken.json.why"]
    );
    assert_eq!(
        names(&work.results()),
        [format!(".{}.json.tmp-x-1", keys[3])]
    );
    let c = store.counts("tiny").unwrap();
    assert_eq!((c.done, c.failed, c.pending), (2, 1, 5));
    assert_eq!(store.consistency().unwrap(), (8, 2, 0));
    let rows = store.job_rows(Some("tiny")).unwrap();
    assert!(
        rows[2]
            .error
            .as_deref()
            .unwrap()
            .contains("cannot read the job file")
    );
    // The recorded result is the run's: the same numbers as running the job here.
    let here = run_job(
        &Job::from_json(&campaign.jobs[0].job_json).unwrap(),
        &Default::default(),
    )
    .unwrap();
    let recorded = &rows[0].result;
    assert_eq!(recorded["seed"], serde_json::json!(here.seed));
    assert_eq!(
        recorded["steps_collapse"],
        serde_json::json!(here.steps_collapse)
    );
    assert_eq!(
        recorded["void_ratio_final"].as_f64(),
        here.measurements.void_ratio_final
    );
    assert_eq!(
        recorded["aor_jgs_deg"].as_f64(),
        here.measurements.aor_jgs_deg
    );

    // Collecting again records nothing.
    let again = run(&["collect", "--db", db_arg]);
    assert_eq!(stdout(&again).trim(), "no result file to collect");
    assert_eq!(store.consistency().unwrap(), (8, 2, 0));

    // A second copy of a recorded job's file, and a file for a job the campaign does not
    // have: reported and skipped.
    let copy = work.results().join(format!("{}.json", keys[0]));
    std::fs::copy(work.collected().join(format!("{}.json", keys[0])), &copy).unwrap();
    let text = std::fs::read_to_string(&copy).unwrap();
    let foreign = text.replace(&keys[0], &"a".repeat(64));
    std::fs::write(
        work.results().join(format!("{}.json", "a".repeat(64))),
        foreign,
    )
    .unwrap();
    let out = run(&["status", "--db", db_arg, "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("is already recorded (done)"), "{err}");
    assert!(
        err.contains(&format!("no job {}", &"a".repeat(12))),
        "{err}"
    );
    assert!(
        err.contains("0 done, 0 failed; 2 skipped, 0 quarantined"),
        "{err}"
    );
    assert_eq!(names(&work.skipped()).len(), 2);
    assert_eq!(store.consistency().unwrap(), (8, 2, 0));
    let listed: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(listed[0]["done"], 2);
    assert!(listed[0].get("slurm").is_none(), "never handed to Slurm");

    // A requeued task does not run a job whose result is in.
    let t0 = run(&["worker", "--manifest", m, "--task", "0"]);
    assert!(t0.status.success());
    assert!(
        stderr(&t0).contains("1 had a result already"),
        "{}",
        stderr(&t0)
    );
    assert_eq!(names(&work.results()).len(), 1, "only the temporary file");
}
