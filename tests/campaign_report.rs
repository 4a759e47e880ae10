//! `report` statistics match a hand computation, and runs that did not settle, failed or
//! have not finished are counted apart, never averaged in.

mod campaign_support;

use aor_campaign::campaign::expand;
use aor_campaign::report::{Format, build, render};
use aor_campaign::run::{Job, RunResult, run_job};
use aor_campaign::scene::RunStatus;
use aor_campaign::store::{Claim, Owner, Store};
use campaign_support::{TINY, run, stdout, temp_dir};

#[test]
fn group_statistics_match_a_hand_computation() {
    let dir = temp_dir("report");
    let db = dir.join("aor.sqlite");
    let mut store = Store::open(&db).unwrap();
    let campaign = expand("tiny.json", TINY).unwrap();
    store
        .register(&campaign.registration(), "tiny.json")
        .unwrap();
    let me = Owner::this_process();
    let template: RunResult = run_job(
        &Job::from_json(&campaign.jobs[0].job_json).unwrap(),
        &Default::default(),
    )
    .unwrap();
    let with = |status, aor: f64| {
        let mut r = template.clone();
        r.status = status;
        r.measurements.aor_deg = Some(aor);
        r
    };
    // Jobs in expansion order: (30, instant) x seeds 1, 2; (30, 1e4) x 2; (40, instant) x 2;
    // (40, 1e4) x 2. The last one stays pending.
    let plan: [Option<Result<RunResult, &str>>; 8] = [
        Some(Ok(with(RunStatus::Settled, 30.0))),
        Some(Ok(with(RunStatus::Settled, 34.0))),
        Some(Ok(with(RunStatus::Settled, 20.0))),
        Some(Ok(with(RunStatus::NotSettled, 99.0))),
        Some(Ok(with(RunStatus::Unstable, 99.0))),
        Some(Err("disk full")),
        Some(Ok(with(RunStatus::Settled, 25.0))),
        None,
    ];
    // Jobs are claimed seed by seed; each gets the outcome of its place in expansion order
    // (the last in either order stays pending).
    for _ in 0..7 {
        let Claim::Job(job) = store.claim(&me, None, &[]).unwrap() else {
            panic!("a job")
        };
        let i = (campaign.jobs.iter().position(|j| j.key == job.key)).expect("a job of the file");
        match plan[i].clone().expect("a job with an outcome") {
            Ok(r) => assert!(
                store
                    .complete(job.id, &me, &serde_json::to_value(&r).unwrap())
                    .unwrap()
            ),
            Err(e) => assert!(store.fail(job.id, &me, e).unwrap()),
        }
    }
    let metrics = vec!["aor_deg".to_string()];
    let reports = build(&store, Some("tiny"), None, Some(&metrics)).unwrap();
    let r = &reports[0];
    assert_eq!(r.by, ["device", "n_part", "wall_speed_factor"]);
    assert_eq!(r.groups.len(), 4);
    let counts = |i: usize| {
        let g = &r.groups[i];
        (g.settled, g.not_settled, g.unstable, g.failed, g.unfinished)
    };
    assert_eq!(counts(0), (2, 0, 0, 0, 0));
    assert_eq!(counts(1), (1, 1, 0, 0, 0));
    assert_eq!(counts(2), (0, 0, 1, 1, 0));
    assert_eq!(counts(3), (1, 0, 0, 0, 1));
    // (30, 34): mean 32, sample std sqrt(((-2)^2 + 2^2) / 1) = sqrt(8).
    let s = r.groups[0].stats[0].unwrap();
    assert_eq!((s.n, s.mean, s.min, s.max), (2, 32.0, 30.0, 34.0));
    assert!((s.std.unwrap() - 8f64.sqrt()).abs() < 1e-12);
    // The not-settled 99 is not averaged in; a single value has no std.
    let s = r.groups[1].stats[0].unwrap();
    assert_eq!((s.n, s.mean, s.std), (1, 20.0, None));
    assert!(
        r.groups[2].stats[0].is_none(),
        "no settled run, no statistics"
    );
    assert_eq!(r.groups[3].stats[0].unwrap().mean, 25.0);
    // Grouping by another parameter pools the groups: n_part 30 has 30, 34, 20.
    let by = vec!["n_part".to_string()];
    let pooled = build(&store, Some("tiny"), Some(&by), Some(&metrics)).unwrap();
    let s = pooled[0].groups[0].stats[0].unwrap();
    assert_eq!((s.n, s.mean), (3, 28.0));
    let std: f64 = ((4.0 + 36.0 + 64.0) / 2.0f64).sqrt();
    assert!((s.std.unwrap() - std).abs() < 1e-12);
    // The same numbers through the command line, as CSV.
    let out = run(&[
        "report",
        "--db",
        db.to_str().unwrap(),
        "--by",
        "n_part",
        "--metrics",
        "aor_deg",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let csv = stdout(&out);
    let line = csv.lines().find(|l| l.starts_with("tiny,30,")).expect(&csv);
    assert!(line.starts_with("tiny,30,aor_deg,3,28,"), "{line}");
    assert!(render(&reports, Format::Markdown).contains("| plane-strain |"));
    // An unknown metric is refused with the list of known ones.
    let bad = vec!["aor".to_string()];
    let e = build(&store, None, None, Some(&bad))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown metric \"aor\"") && e.contains("aor_deg"),
        "{e}"
    );
}
