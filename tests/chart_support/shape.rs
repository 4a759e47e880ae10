//! A shape study's synthetic database: six grains (the study's among them) x three seeds
//! on both devices, the metrics exact planes in the grain's indices plus a scatter that
//! sums to zero over each grain's seeds, so that a regression on the runs recovers the
//! planes exactly. The grain's columns are written by SQL after each result.

use super::Fixture;
use aor_campaign::campaign::expand;
use aor_campaign::run::{Job, RunOptions, RunResult, run_job};
use aor_campaign::scene::RunStatus;
use aor_campaign::store::{Claim, Owner, Store};

const SHAPE: &str = r#"{
  "name": "shape-synth",
  "description": "Test fixture: six grains by three seeds on both devices.",
  "base": { "rho": 10000, "stop": { "generation_min_time_s": 0.1, "repose_min_time_s": 0.1 } },
  "vary": [ { "param": "device", "values": ["plane-strain", "axisymmetric"] } ],
  "seeds": 18
}"#;

const TEMPLATE_JOB: &str = r#"{ "device": "plane-strain", "n_part": 30, "rho": 10000,
  "wall_speed_factor": "instant",
  "stop": { "generation_min_time_s": 0.1, "repose_min_time_s": 0.1 } }"#;

/// The grains: name, convexity, sphericity, elongation; flatness 0.8 for all.
pub const GRAINS: [(&str, f64, f64, f64); 6] = [
    ("jgs-tetra", 0.80, 0.70, 0.90),
    ("sphere", 1.00, 1.00, 1.00),
    ("flake", 0.90, 0.75, 0.60),
    ("rod", 0.70, 0.80, 0.70),
    ("blob", 0.85, 0.60, 0.80),
    ("chip", 0.95, 0.85, 0.50),
];
pub const FLATNESS: f64 = 0.8;
/// The seeds' scatter of the slice-fit AOR, degrees (half of it for the JGS AOR).
pub const SCATTER: [f64; 3] = [-0.3, 0.0, 0.3];
/// The axisymmetric device's run of grain 2, seed 1, did not settle (its scatter is 0,
/// so the others still sum to zero).
pub const NOT_SETTLED: (bool, usize, usize) = (true, 2, 1);

/// The planes: (intercept, convexity, sphericity, elongation) per device and metric.
pub fn plane(axisymmetric: bool, metric: &str) -> [f64; 4] {
    let d = if axisymmetric { 3.0 } else { 0.0 };
    match metric {
        "aor_deg" => [20.0 + d, 10.0, -8.0, 5.0],
        "aor_jgs_deg" => [22.0 + d, 6.0, -4.0, 3.0],
        _ => [0.9, -0.3, 0.1, 0.0],
    }
}

/// A run's metric: the plane at its grain plus its seed's scatter.
pub fn value(axisymmetric: bool, metric: &str, grain: usize, seed: usize) -> f64 {
    let [a, bc, bs, be] = plane(axisymmetric, metric);
    let (_, c, s, e) = GRAINS[grain];
    let scale = match metric {
        "aor_deg" => 1.0,
        "aor_jgs_deg" => 0.5,
        _ => 0.01,
    };
    a + bc * c + bs * s + be * e + scale * SCATTER[seed]
}

/// Builds the database (jobs in expansion order: device, then 18 seeds: grain k / 3,
/// seed k % 3).
pub fn shape_fixture(name: &str) -> Fixture {
    let dir = std::env::temp_dir().join(format!("aor-shape-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("aor.sqlite");
    let state = dir.join("end.json");
    let template: RunResult = run_job(
        &Job::from_json(TEMPLATE_JOB).unwrap(),
        &RunOptions::default(),
    )
    .unwrap();
    let mut store = Store::open(&db).unwrap();
    let campaign = expand("shape-synth.json", SHAPE).unwrap();
    store
        .register(&campaign.registration(), "shape-synth.json")
        .unwrap();
    let me = Owner::this_process();
    let mut grain_of = Vec::new();
    for _ in 0..campaign.jobs.len() {
        let Claim::Job(job) = store.claim(&me, None, &[]).unwrap() else {
            panic!("a job")
        };
        let j: serde_json::Value = serde_json::from_str(&job.job_json).unwrap();
        let axi = j["device"] == "axisymmetric";
        let k = grain_of.iter().filter(|a| **a == axi).count();
        let (g, s) = (k / 3, k % 3);
        let mut r = template.clone();
        r.status = if (axi, g, s) == NOT_SETTLED {
            RunStatus::NotSettled
        } else {
            RunStatus::Settled
        };
        let m = &mut r.measurements;
        m.aor_deg = Some(value(axi, "aor_deg", g, s));
        m.aor_jgs_deg = Some(value(axi, "aor_jgs_deg", g, s));
        m.void_ratio_final = Some(value(axi, "void_ratio_final", g, s));
        let (name, c, sph, e) = GRAINS[g];
        r.grain_name = Some(name.to_string());
        r.grain_hash = Some(format!("sha256:{g:02}{name}"));
        r.grain_convexity = Some(c);
        r.grain_sphericity = Some(sph);
        r.grain_elongation = Some(e);
        r.grain_flatness = Some(FLATNESS);
        // Left without a value: the column a regression on it must refuse.
        r.grain_aspect_ratio = None;
        assert!(
            store
                .complete(job.id, &me, &serde_json::to_value(&r).unwrap())
                .unwrap()
        );
        grain_of.push(axi);
    }
    drop(store);
    Fixture { dir, db, state }
}
