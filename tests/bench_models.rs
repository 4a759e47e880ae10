//! `bench models` on a tiny scene: the structure of its JSON and text, positive and finite
//! figures, consistent counters, a potential packing saved and restored; and the potential
//! pass's counters the same on 1 and 2 threads. No timing is checked.

use aor_campaign::bench::{Settle, potential_packing_box, settle_packing};
use aor_campaign::dem::split::finest_on;
use serde_json::Value;
use std::process::Command;

/// 50 grains settled 0.3 s with damping only, 2 rounds of 20 steps.
const TINY: [&str; 14] = [
    "bench",
    "models",
    "--grains",
    "50",
    "--rounds",
    "2",
    "--steps",
    "20",
    "--settle-max-time",
    "0.3",
    "--rest-max-time",
    "0",
    "--potential-settle-max-time",
    "0.3",
];

fn aor(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn tiny(extra: &[&str]) -> std::process::Output {
    let mut args = TINY.to_vec();
    args.extend(["--potential-rest-max-time", "0"]);
    args.extend(extra);
    let out = aor(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn positive(v: &Value, what: &str) -> f64 {
    let x = v
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: not a number: {v}"));
    assert!(x.is_finite() && x > 0.0, "{what}: {x}");
    x
}

fn count(v: &Value, what: &str) -> u64 {
    v.as_u64()
        .unwrap_or_else(|| panic!("{what}: not a count: {v}"))
}

#[test]
fn bench_models_json_has_both_models_and_consistent_counters() {
    let dir = std::env::temp_dir().join(format!("aor-bench-models-{}", std::process::id()));
    let dir_arg = dir.to_str().expect("a UTF-8 path");
    let out = tiny(&["--json", "--packings", dir_arg]);
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["grains"], 50);
    assert_eq!(v["rounds"], 2);
    assert_eq!(v["steps_per_round"], 20);
    assert_eq!(v["threads"], 1);
    let models = v["models"].as_array().expect("models");
    let names: Vec<&str> = models
        .iter()
        .map(|m| m["model"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["clump", "potential"]);
    assert_eq!(models[0]["grain"], "jgs-tetra");
    assert_eq!(models[1]["grain"], "jgs-tetra-pp");
    for m in models {
        let name = m["model"].as_str().unwrap();
        assert_eq!(m["grains"], 50, "{name}");
        let rate = &m["grain_steps_per_s"];
        assert_eq!(rate["rounds"].as_array().expect("rounds").len(), 2);
        let (lo, med, hi) = (
            positive(&rate["min"], "min"),
            positive(&rate["median"], "median"),
            positive(&rate["max"], "max"),
        );
        assert!(lo <= med && med <= hi, "{name}: {rate}");
        positive(&m["settle"]["time_s"], "settled time");
        let stages = m["stages"].as_array().expect("stages");
        let share: f64 = stages.iter().map(|s| s["share"].as_f64().unwrap()).sum();
        assert!((share - 1.0).abs() < 1e-9, "{name}: shares sum to {share}");
        for s in stages {
            let us = s["us_per_grain_step"].as_f64().expect("time");
            assert!(us.is_finite() && us >= 0.0, "{name}: {s}");
        }
        let has = |stage: &str| stages.iter().any(|s| s["name"] == stage);
        assert!(has("broad-phase") && has("integrate"), "{name}: {stages:?}");
        assert_eq!(has("minimax"), name == "potential", "{name}: {stages:?}");
        assert!(!has("potential"), "{name}: {stages:?}");
    }
    assert!(models[0].get("solver").is_none());
    let s = &models[1]["solver"];
    let (slots, solves, apart) = (
        count(&s["slots"], "slots"),
        count(&s["solves"], "solves"),
        count(&s["apart"], "apart"),
    );
    assert!(solves > 0 && solves <= slots && apart <= solves, "{s}");
    assert!(count(&s["iterations"], "iterations") > 0, "{s}");
    positive(&s["iterations_per_solve"], "iterations per solve");
    let fraction = s["apart_fraction"].as_f64().expect("fraction");
    assert!((0.0..=1.0).contains(&fraction), "{s}");
    let ratio = &v["potential_over_clump"];
    positive(&ratio["median"], "ratio");
    assert_eq!(ratio["rounds"].as_array().expect("rounds").len(), 2);
    // Both packings settled alike: no note.
    assert!(v["notes"].as_array().expect("notes").is_empty(), "{v}");

    // The second run restores both packings: the same scene.
    let again = tiny(&["--json", "--packings", dir_arg]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("50 potential grains restored from"), "{err}");
    let w: Value = serde_json::from_slice(&again.stdout).expect("JSON");
    for k in 0..2 {
        for field in ["contacts_per_grain", "candidates_per_grain"] {
            assert_eq!(w["models"][k][field], models[k][field], "{field}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_models_text_names_the_figures() {
    let out = tiny(&["--potential-solver", "newton,interior-point"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for want in [
        "50 grains each, 1 thread(s), 2 rounds of 20 steps",
        "potential (newton)/clump, time per grain-step:",
        "potential (interior-point)/clump, time per grain-step:",
        "potential/newton step by stage, per grain-step:",
        "potential/interior-point solver:",
        "minimax",
        "iterations per solve",
        "of solves with no contact",
    ] {
        assert!(text.contains(want), "no `{want}` in\n{text}");
    }
}

#[test]
fn bench_models_names_a_bad_flag() {
    let out = aor(&["bench", "models", "--grains", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--grains"), "{err}");
    let out = aor(&["bench", "models", "--potential-settle-max-time=-1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--potential-settle-max-time") && err.contains("-1"),
        "{err}"
    );
    let out = aor(&["bench", "models", "--potential-solver", "newton,simplex"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--potential-solver") && err.contains("simplex"),
        "{err}"
    );
    let out = aor(&["bench", "models", "--rest-ratio", "2"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--rest-ratio"), "{err}");
}

/// The pass's counts are integer sums over the slots: the same on 1 thread and on 2 with
/// every loop split to single items, as the bodies are.
#[test]
fn the_potential_pass_counts_the_same_on_1_and_2_threads() {
    let settle = Settle {
        ke_ratio: 1e-2,
        max_time_s: 0.3,
        rest_ratio: 1e-3,
        rest_max_time_s: 0.0,
    };
    let w =
        settle_packing(potential_packing_box(50, 2), 50, 2, settle, |_, _, _| {}).expect("settles");
    let run = |threads: usize| {
        let mut w = w.clone();
        w.reset_stage_times();
        finest_on(threads, || w.run(200)).unwrap().unwrap();
        let mut c = w.potential_counters().expect("a potential world");
        c.solver_ns = 0;
        (c, w.bodies().position.clone())
    };
    let (one, two) = (run(1), run(2));
    assert!(
        one.0.solves > 0 && one.0.apart <= one.0.solves,
        "{:?}",
        one.0
    );
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
}
