//! `aor-campaign plan`: the estimate before a campaign runs (model times, calibrated rates),
//! and after (the campaign's own runs), checked against what the runs did.

mod campaign_support;

use campaign_support::*;
use serde_json::Value;

fn plan_json(file: &std::path::Path, db: &std::path::Path) -> Value {
    let o = run(&[
        "plan",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--workers",
        "2",
        "--slurm-tasks",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

#[test]
fn plan_prices_a_campaign_before_and_after_it_runs() {
    let dir = temp_dir("plan");
    let file = write_campaign(&dir, "tiny.json", TINY);
    let db = dir.join("aor.sqlite");

    // Before: model times, this machine's calibration (then cached beside the database).
    let before = plan_json(&file, &db);
    assert_eq!(before["jobs"], 8);
    assert_eq!(before["jobs_left"], 8);
    assert!(num(&before, "core_hours") > 0.0 && num(&before, "wall_s") > 0.0);
    assert!(num(&before, "slurm_wall_s") <= num(&before, "wall_s"));
    let groups = before["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 4);
    for g in groups {
        assert_eq!(g["times_source"], "model", "{g}");
        assert_eq!(g["rates"]["source"], "calibration", "{g}");
        assert!(num(g, "core_hours") > 0.0);
    }
    let cache = dir.join(".aor-cache");
    assert!(cache.join("plan-rates-plane-strain-clump.json").exists());

    // Running it prints the summary first.
    let o = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--workers",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("plan tiny: 8 of 8 jobs left"),
        "{}",
        stderr(&o)
    );

    // The model's steps, against the runs' (deterministic): the campaign's total within
    // 30 % (a group of two seeds of 30 grains scatters more than that by itself).
    let rows: Value = serde_json::from_str(&stdout(&run(&[
        "export",
        "--db",
        db.to_str().unwrap(),
        "--format",
        "json",
    ])))
    .unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 8);
    let actual: f64 = rows
        .iter()
        .map(|r| num(&r["result"], "steps_collapse") + num(&r["result"], "steps_generation"))
        .sum();
    let estimated: f64 = groups
        .iter()
        .map(|g| 2.0 * (num(g, "steps_collapse") + num(g, "steps_generation")))
        .sum();
    assert!(
        (estimated / actual - 1.0).abs() < 0.3,
        "{estimated} steps estimated, {actual} run"
    );

    // After: the campaign's own times and rates; what is left costs nothing, and the whole
    // campaign's estimate is the runs' measured time (up to each group's rounding).
    let after = plan_json(&file, &db);
    assert_eq!(after["jobs_left"], 0);
    assert_eq!(num(&after, "core_hours_left"), 0.0);
    assert_eq!(num(&after, "wall_s"), 0.0);
    for g in after["groups"].as_array().unwrap() {
        assert_eq!(g["times_source"], "stored-runs", "{g}");
        assert_eq!(g["rates"]["source"], "campaign-runs", "{g}");
    }
    let measured: f64 = rows
        .iter()
        .map(|r| {
            let r = &r["result"];
            num(r, "wall_s_generation") + num(r, "wall_s_collapse") + num(r, "wall_s_measure")
        })
        .sum();
    let estimated = num(&after, "core_hours") * 3600.0;
    assert!(
        (estimated / measured - 1.0).abs() < 0.1,
        "{estimated} s estimated from the runs, {measured} s measured"
    );

    // `status` prints the plan of what is left, from the stored runs.
    let o = run(&["status", "--db", db.to_str().unwrap()]);
    assert!(
        !stdout(&o).contains("plan tiny"),
        "nothing left: {}",
        stdout(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_names_a_bad_campaign_file() {
    let dir = temp_dir("plan-bad");
    let file = write_campaign(
        &dir,
        "bad.json",
        r#"{"name": "bad", "base": {"device": "plane-strain", "rho": -1}, "seeds": 1}"#,
    );
    let o = run(&[
        "plan",
        file.to_str().unwrap(),
        "--db",
        dir.join("a.sqlite").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("rho"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
