//! A bad campaign file gives an error naming the file, the JSON path and what was expected,
//! and nothing is written to the database.

mod campaign_support;

use aor_campaign::campaign::expand;
use aor_campaign::store::Store;
use campaign_support::{TINY, run, stderr, temp_dir, write_campaign};

fn error_of(text: &str) -> String {
    expand("campaigns/x.json", text).unwrap_err().to_string()
}

#[test]
fn a_negative_grain_count_names_its_place_and_nothing_is_written() {
    let dir = temp_dir("bad-file");
    let bad = TINY.replace("[30, 40]", "[30, -10]");
    let file = write_campaign(&dir, "bad.json", &bad);
    let db = dir.join("aor.sqlite");
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains(&format!(
            "{}: vary[0].values[1]: n_part must be a positive integer, got -10",
            file.display()
        )),
        "{}",
        stderr(&out)
    );
    assert!(!db.exists(), "a bad file creates no database");
    // With a database already there, nothing is added to it either.
    let good = write_campaign(&dir, "good.json", TINY);
    let ok = run(&[
        "submit",
        good.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--no-run",
    ]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let renamed = bad.replace("\"tiny\"", "\"tiny-bad\"");
    let file = write_campaign(&dir, "bad2.json", &renamed);
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let store = Store::open(&db).unwrap();
    assert_eq!(store.campaigns().unwrap().len(), 1);
    assert_eq!(store.consistency().unwrap(), (8, 0, 0));
}

#[test]
fn each_kind_of_mistake_is_named_where_it_is() {
    let cases = [
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": 2, \"color\": 1"),
            "unknown field `color`",
        ),
        (
            TINY.replace("\"rho\": 10000", "\"rho\": 10000, \"n_prt\": 5"),
            "base: unknown field `n_prt`",
        ),
        (
            TINY.replace("[\"instant\", 10000]", "[\"instant\", \"fast\"]"),
            "vary[1].values[1]: wall_speed_factor must be a number or \"instant\", got \"fast\"",
        ),
        (
            TINY.replace("[30, 40]", "[-1, 40]")
                .replace("\"n_part\"", "\"contact.kn\""),
            "vary[0].values[0]: contact.kn must lie in [1e-3, 1e12] N/m, got -1.0",
        ),
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": [1, 1]"),
            "seeds: seeds: a seed is listed twice",
        ),
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": 100000000000"),
            "seeds: seeds: a count of 100000000000 is above the 100000 seeds a campaign may have",
        ),
        (
            TINY.replace(
                "\"seeds\": 2",
                "\"seeds\": {\"count\": 2, \"first\": 18446744073709551615}",
            ),
            "seeds: seeds: 2 seeds from 18446744073709551615 pass the largest seed",
        ),
        (
            TINY.replace(
                "{ \"param\": \"n_part\", \"values\": [30, 40] }",
                "{ \"params\": [\"n_part\", \"rho\"], \"values\": [[30, 1000], [40]] }",
            ),
            "vary[0].values[1]: expected a list of 2 values (n_part, rho), got [40]",
        ),
        (
            TINY.replace(
                "{ \"param\": \"n_part\", \"values\": [30, 40] }",
                "{ \"param\": \"n_part\", \"per_device\": { \"axisymmetric\": [30] } }",
            ),
            "vary[0].per_device: no values for the plane-strain device",
        ),
        (
            TINY.replace("\"rho\": 10000", "\"rho\": 10000, \"seed\": 4"),
            "base.seed: seeds come from the campaign's \"seeds\"",
        ),
        (
            TINY.replace(
                "\"seeds\": 2",
                "\"seeds\": 2, \"device_overrides\": { \"plane-strain\": { \"n_part\": 50 } }",
            ),
            "device_overrides.plane-strain.n_part: n_part also varies in vary[0]",
        ),
    ];
    for (text, expected) in cases {
        let e = error_of(&text);
        assert!(e.starts_with("campaigns/x.json: "), "{e}");
        assert!(e.contains(expected), "expected {expected:?} in {e:?}");
    }
}

#[test]
fn a_duplicate_key_is_refused_at_every_depth_naming_its_path() {
    let cases = [
        (
            TINY.replace("\"rho\": 10000", "\"rho\": 10000, \"rho\": 5"),
            "base.rho: the key \"rho\" is given twice",
        ),
        (
            TINY.replace(
                "\"generation_min_time_s\": 0.1",
                "\"generation_min_time_s\": 0.1, \"generation_min_time_s\": 0.2",
            ),
            "base.stop.generation_min_time_s: the key \"generation_min_time_s\" is given twice",
        ),
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": 2, \"seeds\": 3"),
            "campaigns/x.json: seeds: the key \"seeds\" is given twice",
        ),
        (
            TINY.replace(
                "{ \"param\": \"n_part\", \"values\": [30, 40] }",
                "{ \"param\": \"n_part\", \"param\": \"rho\", \"values\": [30, 40] }",
            ),
            "vary[0].param: the key \"param\" is given twice",
        ),
    ];
    for (text, expected) in &cases {
        assert_ne!(text, TINY, "the case applies");
        let e = error_of(text);
        assert!(e.contains(expected), "{e}\nexpected: {expected}");
    }
    // Through `submit`: refused, nothing written.
    let dir = temp_dir("dup-key");
    let file = write_campaign(&dir, "dup.json", &cases[0].0);
    let db = dir.join("aor.sqlite");
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("base.rho"), "{}", stderr(&out));
    assert!(!db.exists());
    // A calibration file alike.
    let cal = campaign_support::TINY_CALIBRATION
        .replace("\"n_part\": 60,", "\"n_part\": 60, \"n_part\": 61,");
    let e = aor_campaign::calibrate::parse("calibrations/x.json", &cal)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("calibrations/x.json: base.n_part: the key \"n_part\" is given twice"),
        "{e}"
    );
    let cal = campaign_support::TINY_CALIBRATION.replace("\"sd\": 2,", "\"sd\": 2, \"sd\": 3,");
    let e = aor_campaign::calibrate::parse("c.json", &cal)
        .unwrap_err()
        .to_string();
    assert!(e.contains("targets[0].sd"), "{e}");
    // And a job file.
    let job = aor_campaign::run::Job::from_json(
        r#"{"device": "plane-strain", "contact": {"kn": 1e6, "kn": 2e6}}"#,
    )
    .unwrap_err();
    assert!(job.contains("contact.kn"), "{job}");
}

#[test]
fn names_dot_and_dotdot_are_refused() {
    for name in [".", ".."] {
        let text = TINY.replace("\"tiny\"", &format!("{name:?}"));
        let e = error_of(&text);
        assert!(e.contains("name:") && e.contains("folder"), "{name}: {e}");
        let cal = campaign_support::TINY_CALIBRATION.replace("\"tiny-cal\"", &format!("{name:?}"));
        let e = aor_campaign::calibrate::parse("c.json", &cal)
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.json: name:"), "{name}: {e}");
    }
    for name in ["-x", ".hidden", "_x"] {
        let e = error_of(&TINY.replace("\"tiny\"", &format!("{name:?}")));
        assert!(
            e.contains("must start with a letter or a digit"),
            "{name}: {e}"
        );
    }
    // Dots among other characters stay allowed; a name too long for a folder does not.
    assert!(expand("x.json", &TINY.replace("\"tiny\"", "\"tiny.v2\"")).is_ok());
    let long = "n".repeat(101);
    let e = error_of(&TINY.replace("\"tiny\"", &format!("{long:?}")));
    assert!(e.contains("101 characters") && e.contains("100"), "{e}");
}

#[test]
fn a_huge_description_or_product_is_refused_with_its_figure_before_any_job() {
    let big = "x".repeat(10 * 1024 * 1024);
    let text = TINY.replace(
        "Test fixture: tiny plane-strain runs of about a second each.",
        &big,
    );
    let e = error_of(&text);
    assert!(
        e.contains("description: the description has 10485760 bytes, more than the 65536"),
        "{}",
        &e[..e.len().min(300)]
    );
    let cal = campaign_support::TINY_CALIBRATION.replace("calibration test fixture", &big);
    let e = aor_campaign::calibrate::parse("c.json", &cal)
        .unwrap_err()
        .to_string();
    assert!(e.contains("description: the description has 10485760 bytes"));
    // 500,000 values on 2 seeds: refused at once, with the figure.
    let values: Vec<String> = (1..=500_000).map(|i| i.to_string()).collect();
    let text = TINY.replace("[30, 40]", &format!("[{}]", values.join(", ")));
    let t = std::time::Instant::now();
    let e = error_of(&text);
    assert!(
        e.contains("vary: the vary blocks and seeds make 2000000 jobs, more than the 100000"),
        "{e}"
    );
    assert!(t.elapsed().as_secs_f64() < 10.0, "{:?}", t.elapsed());
    // Counted per device: values per device multiply only their device's jobs.
    let per_device = TINY.replace(
        "{ \"param\": \"n_part\", \"values\": [30, 40] }",
        &format!(
            "{{ \"param\": \"n_part\", \"per_device\": {{ \"plane-strain\": [{}] }} }}",
            (1..=30_000)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    );
    let e = error_of(&per_device);
    assert!(e.contains("make 120000 jobs"), "{e}");
    let cal = campaign_support::TINY_CALIBRATION
        .replace("\"budget_runs\": 14", "\"budget_runs\": 1000000");
    let e = aor_campaign::calibrate::parse("c.json", &cal)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("budget_runs: 1000000 runs is more than the 100000"),
        "{e}"
    );
}

#[test]
fn a_flag_that_names_nothing_or_zero_is_refused() {
    let dir = temp_dir("flags-nothing");
    let file = write_campaign(&dir, "tiny.json", TINY);
    let db = dir.join("aor.sqlite");
    let (f, d) = (file.to_str().unwrap(), db.to_str().unwrap());
    let out = run(&["submit", f, "--db", d, "--no-run"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = dir.join("h.svg");
    let cases: [(&[&str], &str); 7] = [
        (
            &[
                "chart",
                "hist",
                "--db",
                d,
                "--campaign",
                "tiny",
                "--bins",
                "0",
                "-o",
                svg.to_str().unwrap(),
            ],
            "invalid value '0' for '--bins <BINS>'",
        ),
        (
            &["export", "--db", d, "--campaign", "nope", "--format", "csv"],
            "no campaign \"nope\"",
        ),
        (
            &["collect", "--db", d, "--campaign", "nope"],
            "no campaign \"nope\"",
        ),
        (
            &["report", "--db", d, "--by", "n_prt"],
            "--by n_prt: no job of campaign tiny has this parameter",
        ),
        (
            &[
                "report",
                "--db",
                d,
                "--compare",
                "tiny:n_part=30,tiny:n_part=50",
            ],
            "--compare tiny:n_part=50: no job of campaign tiny has n_part=50",
        ),
        (
            &["submit", f, "--db", d, "--no-run", "--workers", "0"],
            "invalid value '0' for '--workers <WORKERS>'",
        ),
        (
            &["plan", f, "--slurm-tasks", "0"],
            "invalid value '0' for '--slurm-tasks <SLURM_TASKS>'",
        ),
    ];
    for (args, expected) in cases {
        let out = run(args);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            stderr(&out).contains(expected),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    // What does name something still works.
    let out = run(&["report", "--db", d, "--by", "n_part"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// A vary value is judged in the base job: `potential_solver` varies over a potential
/// base, and is refused at its place over a clump base.
#[test]
fn a_vary_value_is_judged_with_the_base_it_joins() {
    let file = |model: &str| {
        format!(
            r#"{{"name": "s", "base": {{"device": "plane-strain", "model": "{model}", "n_part": 30}},
                "vary": [{{"param": "potential_solver", "values": ["interior-point", "newton"]}}],
                "seeds": 1}}"#
        )
    };
    let c = expand("campaigns/x.json", &file("potential")).unwrap();
    assert_eq!(c.jobs.len(), 2);
    let e = error_of(&file("clump"));
    assert!(
        e.contains("vary[0].values[0]") && e.contains("\"potential\" only"),
        "{e}"
    );
}
