//! Golden results: small scenes of both devices and of potential particles whose whole
//! result (every field but wall-clock times and file paths, `RunResult::physics`) is pinned
//! in `tests/golden/*.json`, on 1 thread and on 2 threads with every loop split down to
//! single items (a small scene's loops would not split otherwise, and a 2-thread run would
//! prove nothing). The comparison is exact: the kernel is deterministic, so any change of
//! the physics, of a default or of the order of a floating-point sum moves some field.
//!
//! A change that moves the physics on purpose updates the pins in the same commit, and says
//! why in its message:
//!
//!     AOR_UPDATE_GOLDEN=1 cargo test --release golden -- --include-ignored
//!
//! The study-size reference run (the YADE-like plane-strain scene, 2,150 grains, seed 1) is
//! pinned the same way behind `#[ignore]` (about a minute and a half):
//!
//!     cargo test --release golden -- --ignored

use aor_campaign::bench::compare::yade_like_job;
use aor_campaign::dem::split::finest_on;
use aor_campaign::run::{Job, RunOptions, run_job};
use serde_json::Value;
use std::path::PathBuf;

fn pin_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.json"))
}

/// The job's physics on a fresh pool of `threads` threads, every loop split to single items.
fn physics_on(job: &Job, threads: usize) -> Value {
    finest_on(threads, || {
        run_job(job, &RunOptions::default())
            .expect("the job runs")
            .physics()
    })
    .expect("a thread pool")
}

/// Every JSON path where `got` differs from `pinned`, with both values.
fn differences(path: &str, pinned: &Value, got: &Value, out: &mut Vec<String>) {
    match (pinned, got) {
        (Value::Object(a), Value::Object(b)) => {
            for k in a.keys().chain(b.keys().filter(|k| !a.contains_key(*k))) {
                let (x, y) = (a.get(k), b.get(k));
                let at = format!("{path}.{k}");
                match (x, y) {
                    (Some(x), Some(y)) => differences(&at, x, y, out),
                    _ => out.push(format!("{at}: pinned {x:?}, got {y:?}")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(&format!("{path}[{i}]"), x, y, out);
            }
        }
        _ if pinned != got => out.push(format!("{path}: pinned {pinned}, got {got}")),
        _ => {}
    }
}

/// Checks the job's physics against the pin `name` on 1 thread, then on 2 threads with every
/// loop split to single items. Under `AOR_UPDATE_GOLDEN=1` the 1-thread result rewrites the
/// pin first, and the 2-thread result is still checked against it.
fn check_on_1_and_2_threads(name: &str, job: &Job) {
    let path = pin_path(name);
    let one = physics_on(job, 1);
    if std::env::var_os("AOR_UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        let text = serde_json::to_string_pretty(&one).expect("plain data") + "\n";
        std::fs::write(&path, text).expect("the pin is written");
        eprintln!("golden {name}: pin rewritten at {}", path.display());
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "golden {name}: no pin at {} ({e}); write it with AOR_UPDATE_GOLDEN=1",
            path.display()
        )
    });
    let pinned: Value = serde_json::from_str(&text).expect("the pin is JSON");
    for (threads, got) in [(1, one), (2, physics_on(job, 2))] {
        let mut diff = Vec::new();
        differences("", &pinned, &got, &mut diff);
        let shown = diff.len().min(25);
        assert!(
            diff.is_empty(),
            "golden {name} on {threads} thread(s): {} field(s) differ from {}:\n  {}{}\nIf the \
             physics changed on purpose, rerun with AOR_UPDATE_GOLDEN=1 cargo test --release \
             golden -- --include-ignored and commit the pins with the reason.",
            diff.len(),
            path.display(),
            diff[..shown].join("\n  "),
            if diff.len() > shown { "\n  ..." } else { "" }
        );
    }
}

fn job(text: &str) -> Job {
    Job::from_json(text).expect("a valid job")
}

/// Plane strain, 300 clumps, the default "measured" contact draws, the fastest wall speed
/// of the study's plane-strain series.
fn plane_strain_clumps() -> Job {
    job(
        r#"{"device": "plane-strain", "n_part": 300, "seed": 7, "rho": 10000,
            "wall_speed_factor": 10000}"#,
    )
}

/// Axisymmetric, 300 clumps, the device's largest wall speed factor (10).
fn axisymmetric_clumps() -> Job {
    job(
        r#"{"device": "axisymmetric", "n_part": 300, "seed": 7, "rho": 10000,
            "wall_speed_factor": 10}"#,
    )
}

/// Plane strain, 40 potential particles with the study's potential-particle contact set.
fn plane_strain_potential() -> Job {
    job(
        r#"{"device": "plane-strain", "model": "potential", "n_part": 40, "seed": 7,
            "rho": 1111, "wall_speed_factor": 1000,
            "contact": {"kn": 1200, "ks_over_kn": 0.2, "phi_pp": {"fixed": 35.5},
                        "phi_pw": {"fixed": 27.2}, "e_n_pp": {"fixed": 0.8},
                        "e_n_pw": {"fixed": 0.8}, "damping": "ratio"}}"#,
    )
}

/// Plane strain, 200 grains of a user's own: a bent trimer given inline, sized to the
/// study's volume.
fn plane_strain_user_grain() -> Job {
    job(
        r#"{"device": "plane-strain", "n_part": 200, "seed": 7, "rho": 10000,
            "wall_speed_factor": 10000,
            "grain": {"name": "bent-trimer", "volume": 3.3304e-7,
                      "spheres": [[-1.2, 0, 0, 1], [0, 0, 0, 0.9], [0.6, 1.0, 0, 0.8]]}}"#,
    )
}

#[test]
fn golden_plane_strain_user_grain() {
    check_on_1_and_2_threads("plane-strain-user-grain", &plane_strain_user_grain());
}

#[test]
fn golden_plane_strain_clumps() {
    check_on_1_and_2_threads("plane-strain-clumps", &plane_strain_clumps());
}

#[test]
fn golden_axisymmetric_clumps() {
    check_on_1_and_2_threads("axisymmetric-clumps", &axisymmetric_clumps());
}

#[test]
fn golden_plane_strain_potential() {
    check_on_1_and_2_threads("plane-strain-potential", &plane_strain_potential());
}

/// The same scene with the interior-point solver, the default before the Newton solver:
/// its pin is the one that scene had then, so that its runs (campaigns/pp-solver.json's
/// reference) are the earlier ones bit for bit.
#[test]
fn golden_plane_strain_potential_interior_point() {
    let mut job = plane_strain_potential();
    job.potential_solver = aor_campaign::dem::potential::Solver::InteriorPoint;
    check_on_1_and_2_threads("plane-strain-potential-interior-point", &job);
}

/// The YADE-like reference run of `bench compare` (plane strain, 2,150 grains, seed 1),
/// whose angle and lost grains the performance figures quote.
#[test]
#[ignore = "a study-size run: cargo test --release golden -- --ignored"]
fn golden_yade_like_reference_seed_1() {
    let job = yade_like_job(1);
    check_on_1_and_2_threads("yade-like-seed-1", &job);
    let pinned: Value =
        serde_json::from_str(&std::fs::read_to_string(pin_path("yade-like-seed-1")).unwrap())
            .unwrap();
    assert_eq!(pinned["aor_deg"], serde_json::json!(35.80592072359776));
    assert_eq!(pinned["lost_particles"], serde_json::json!(1317));
}
