//! Shared by the chart and report-analysis tests: a small database of synthetic results
//! (one real tiny run as the template, its end state saved), made through the store's API.

#![allow(dead_code)]

pub mod shape;

use aor_campaign::campaign::expand;
use aor_campaign::run::{Job, RunOptions, RunResult, run_job};
use aor_campaign::scene::RunStatus;
use aor_campaign::store::{Claim, Owner, Store};
use std::path::{Path, PathBuf};

pub const SYNTH: &str = r#"{
  "name": "synth",
  "description": "Test fixture: synthetic results on both devices, four sizes, two wall speeds.",
  "base": { "rho": 10000, "stop": { "generation_min_time_s": 0.1, "repose_min_time_s": 0.1 } },
  "vary": [
    { "param": "device", "values": ["plane-strain", "axisymmetric"] },
    { "param": "n_part", "values": [30, 40, 60, 80] },
    { "param": "wall_speed_factor", "per_device": {
        "plane-strain": [1000, 10000], "axisymmetric": [5, 10] } }
  ],
  "seeds": 3
}"#;

const TEMPLATE_JOB: &str = r#"{ "device": "plane-strain", "n_part": 30, "rho": 10000,
  "wall_speed_factor": "instant",
  "stop": { "generation_min_time_s": 0.1, "repose_min_time_s": 0.1 } }"#;

/// The synthetic angle of a job: a known size effect, a device offset, a small speed
/// effect and a scatter by job index of about ±0.5°.
pub fn synthetic_aor(axisymmetric: bool, n: f64, fast: bool, index: u64) -> f64 {
    let scatter = [-0.5, 0.1, 0.4, -0.2, 0.3, -0.1][(index % 6) as usize];
    25.0 + if axisymmetric { 3.0 } else { 0.0 }
        + 6.0 * (-n / 30.0).exp()
        + if fast { 0.3 } else { 0.0 }
        + scatter
}

pub struct Fixture {
    pub dir: PathBuf,
    pub db: PathBuf,
    pub state: PathBuf,
}

/// Builds (once per test binary and name) the database: every job completed with a
/// synthetic result, except the last job of the campaign (failed) and the one before it
/// (not settled).
pub fn fixture(name: &str) -> Fixture {
    let dir = std::env::temp_dir().join(format!("aor-chart-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("aor.sqlite");
    let state = dir.join("end.json");
    let opts = RunOptions {
        save_state: Some(state.clone()),
        ..Default::default()
    };
    let template: RunResult = run_job(&Job::from_json(TEMPLATE_JOB).unwrap(), &opts).unwrap();
    let mut store = Store::open(&db).unwrap();
    let campaign = expand("synth.json", SYNTH).unwrap();
    let total = campaign.jobs.len();
    store
        .register(&campaign.registration(), "synth.json")
        .unwrap();
    let me = Owner::this_process();
    for _ in 0..total {
        let Claim::Job(job) = store.claim(&me, None, &[]).unwrap() else {
            panic!("a job")
        };
        // The job's place in expansion order (jobs are claimed seed by seed).
        let i = (campaign.jobs.iter().position(|j| j.key == job.key)).expect("a job of the file");
        if i == total - 1 {
            assert!(store.fail(job.id, &me, "disk full").unwrap());
            continue;
        }
        let j: serde_json::Value = serde_json::from_str(&job.job_json).unwrap();
        let axi = j["device"] == "axisymmetric";
        let n = j["n_part"].as_f64().unwrap();
        let w = j["wall_speed_factor"].as_f64().unwrap();
        let fast = w == 10000.0 || w == 10.0;
        let mut r = template.clone();
        r.status = if i == total - 2 {
            RunStatus::NotSettled
        } else {
            RunStatus::Settled
        };
        r.n_part = n as usize;
        r.wall_s_generation = 0.0;
        r.wall_s_measure = 0.01;
        r.wall_s_collapse = n / 30.0 * if fast { 1.0 } else { 8.0 };
        let m = &mut r.measurements;
        m.aor_deg = Some(synthetic_aor(axi, n, fast, i as u64));
        m.void_ratio_initial_reference = Some(0.5);
        m.void_ratio_initial = Some(0.48);
        m.void_ratio_final = Some(0.62 - 0.001 * n);
        m.mean_stress_pa = Some(20.0 * n);
        m.phi_mob_deg = Some(m.aor_deg.unwrap() - 4.0);
        assert!(
            store
                .complete(job.id, &me, &serde_json::to_value(&r).unwrap())
                .unwrap()
        );
    }
    Fixture { dir, db, state }
}

pub fn bin(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(args)
        .output()
        .expect("the binary starts")
}

pub fn db_arg(f: &Fixture) -> String {
    f.db.display().to_string()
}

pub fn path_str(p: &Path) -> String {
    p.display().to_string()
}
