//! `report --fits` and `report --compare` on a small synthetic database: the numbers match
//! a computation made here (statrs for the t distribution), with the runs left out counted.

mod chart_support;

use chart_support::{bin, db_arg, fixture, synthetic_aor};
use serde_json::Value;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Welch's test of two samples given as (mean, sample variance, n): the standard error of
/// the difference, the Welch–Satterthwaite degrees of freedom and the two-sided p-value.
fn welch_by_hand(a: (f64, f64, f64), b: (f64, f64, f64)) -> (f64, f64, f64) {
    let (va, vb) = (a.1 / a.2, b.1 / b.2);
    let se = (va + vb).sqrt();
    let dof = (va + vb).powi(2) / (va * va / (a.2 - 1.0) + vb * vb / (b.2 - 1.0));
    let t = (a.0 - b.0) / se;
    (
        se,
        dof,
        2.0 * StudentsT::new(0.0, 1.0, dof).unwrap().cdf(-t.abs()),
    )
}

fn json(args: &[&str]) -> Value {
    let o = bin(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn compare_and_fits_match_hand_computations() {
    let f = fixture("analysis");
    let db = db_arg(&f);
    // Plane strain, n_part 30: wall speed 1000 against 10000 (jobs in expansion order:
    // device, n_part, wall speed, seed: indices 0-2 and 3-5).
    let v = json(&[
        "report",
        "--db",
        &db,
        "--format",
        "json",
        "--metrics",
        "aor_deg",
        "--compare",
        "synth:n_part=30:wall_speed_factor=1000,synth:n_part=30:wall_speed_factor=10000",
    ]);
    let list = v["comparisons"].as_array().unwrap();
    assert_eq!(list.len(), 1, "one per device present in either side");
    let c = list.iter().find(|c| c["device"] == "plane-strain").unwrap();
    let a: Vec<f64> = (0..3)
        .map(|i| synthetic_aor(false, 30.0, false, i))
        .collect();
    let b: Vec<f64> = (3..6)
        .map(|i| synthetic_aor(false, 30.0, true, i))
        .collect();
    let mv = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (
            m,
            x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64,
        )
    };
    let ((ma, va), (mb, vb)) = (mv(&a), mv(&b));
    let (se, dof, p) = welch_by_hand((ma, va, 3.0), (mb, vb, 3.0));
    let w = &c["welch"];
    assert!((w["diff"].as_f64().unwrap() - (ma - mb)).abs() < 1e-9);
    assert!((w["se"].as_f64().unwrap() - se).abs() < 1e-9);
    assert!((w["dof"].as_f64().unwrap() - dof).abs() < 1e-9);
    assert!((w["p"].as_f64().unwrap() - p).abs() < 1e-9);
    assert_eq!(c["a"]["stats"]["n"], 3);
    // The axisymmetric side selects nothing (its speeds are 5 and 10): no test, said so.
    let axi = list.iter().find(|c| c["device"] == "axisymmetric");
    assert!(axi.is_none(), "no axisymmetric run matches either side");

    // The last axisymmetric group lost one run to a failure and one to not settling.
    let v = json(&[
        "report",
        "--db",
        &db,
        "--format",
        "json",
        "--metrics",
        "aor_deg",
        "--compare",
        "synth:device=axisymmetric:n_part=80:wall_speed_factor=5,synth:device=axisymmetric:n_part=80:wall_speed_factor=10",
    ]);
    let c = &v["comparisons"][0];
    assert_eq!(c["b"]["stats"]["n"], 1);
    assert_eq!(c["b"]["left_out"]["failed"], 1);
    assert_eq!(c["b"]["left_out"]["not_settled"], 1);
    assert!(c["welch"].is_null(), "one run has no spread: no test");

    // Fits: the synthetic size effect 6 exp(-N/30) on top of 25 (+ 3 axisymmetric,
    // + 0.3 fast), with a scatter of ±0.5: alpha(inf) within 3 standard errors.
    let v = json(&["report", "--db", &db, "--format", "json", "--fits"]);
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 4, "device x wall speed");
    for s in fits {
        let label = s["label"].as_str().unwrap();
        let fast = label.ends_with("=10000") || label.ends_with("=10");
        let a_true =
            25.0 + if label.starts_with("axisymmetric") {
                3.0
            } else {
                0.0
            } + if fast { 0.3 } else { 0.0 };
        let fit = &s["fit"];
        let (a, se) = (fit["a"].as_f64().unwrap(), fit["se_a"].as_f64().unwrap());
        assert!(
            (a - a_true).abs() < 3.0 * se + 0.2,
            "{label}: a {a} ± {se} against {a_true}"
        );
        assert!(fit["c"].as_f64().unwrap() < 0.0, "{label}: decays");
    }
    let last = fits
        .iter()
        .find(|s| s["label"] == "axisymmetric, wall_speed_factor=10")
        .unwrap();
    assert_eq!(last["left_out"]["failed"], 1);
    // The table says the same in words.
    let o = bin(&["report", "--db", &db, "--fits"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("alpha_inf")
            && text.contains("left out: 1 not settled, 0 unstable, 1 failed"),
        "{text}"
    );
}

#[test]
fn equivalence_reads_its_margins_from_a_file_and_names_a_bad_one() {
    let f = fixture("equivalence");
    let db = db_arg(&f);
    // Plane strain against n_part 30: 40 is 0.6 deg lower (the synthetic size effect),
    // 60 and 80 further off; a 1.5 deg margin on six runs a side.
    let spec = f.dir.join("margins.json");
    std::fs::write(
        &spec,
        r#"{ "campaign": "synth", "x": "n_part", "reference": 30,
             "margins": { "plane-strain": { "aor_deg": 1.5 } } }"#,
    )
    .unwrap();
    let spec_arg = spec.display().to_string();
    let v = json(&[
        "report",
        "--db",
        &db,
        "--format",
        "json",
        "--equivalence",
        &spec_arg,
    ]);
    let d = &v["devices"][0];
    assert_eq!(d["device"], "plane-strain");
    assert_eq!(d["reference_runs"], 6);
    let steps = d["steps"].as_array().unwrap();
    let xs: Vec<f64> = steps.iter().map(|s| s["x"].as_f64().unwrap()).collect();
    assert_eq!(xs, [40.0, 60.0, 80.0]);
    let at = |i: usize| &steps[i]["tests"][0]["tost"];
    // The difference of means is the synthetic size effect (the scatter is shared).
    let mean = |n: f64| -> f64 {
        let idx: Vec<u64> = match n as u64 {
            30 => (0..6).collect(),
            40 => (6..12).collect(),
            _ => unreachable!(),
        };
        idx.iter()
            .map(|&i| synthetic_aor(false, n, (i % 6) >= 3, i))
            .sum::<f64>()
            / 6.0
    };
    let diff = at(0)["diff"].as_f64().unwrap();
    assert!((diff - (mean(40.0) - mean(30.0))).abs() < 1e-9, "{diff}");
    let (lo, hi) = (at(0)["lo"].as_f64().unwrap(), at(0)["hi"].as_f64().unwrap());
    assert_eq!(at(0)["equivalent"], lo > -1.5 && hi < 1.5);
    // n_part 80 is 1.8 deg off: not equivalent, and nothing after a failed step is free.
    assert_eq!(at(2)["equivalent"], false);
    assert_eq!(steps[2]["free"], false);
    std::fs::write(
        &spec,
        r#"{ "campaign": "synth", "x": "n_part", "reference": 30,
             "margins": { "plane-strain": { "aor_degrees": 1.5 } } }"#,
    )
    .unwrap();
    let o = bin(&["report", "--db", &db, "--equivalence", &spec_arg]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("margins.plane-strain.aor_degrees") && err.contains("unknown metric"),
        "{err}"
    );
}

#[test]
fn measured_compares_each_group_with_an_experiment_by_welch() {
    let f = fixture("measured");
    let db = db_arg(&f);
    let v = json(&[
        "report",
        "--db",
        &db,
        "--format",
        "json",
        "--by",
        "device,n_part,wall_speed_factor",
        "--measured",
        "aor_deg=27.5,0.9,50",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 16, "one per group of the fixture");
    // Plane strain, n_part 30, wall speed 1000: the fixture's first three runs.
    let r = rows
        .iter()
        .find(|r| r["values"] == serde_json::json!(["plane-strain", 30, 1000.0]))
        .or_else(|| {
            rows.iter()
                .find(|r| r["values"] == serde_json::json!(["plane-strain", 30, 1000]))
        })
        .unwrap();
    let a: Vec<f64> = (0..3)
        .map(|i| synthetic_aor(false, 30.0, false, i))
        .collect();
    let m = a.iter().sum::<f64>() / 3.0;
    let va = a.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 2.0;
    let (se, _, p) = welch_by_hand((m, va, 3.0), (27.5, 0.81, 50.0));
    let w = &r["welch"];
    assert!(
        (w["diff"].as_f64().unwrap() - (m - 27.5)).abs() < 1e-9,
        "{r}"
    );
    assert!((w["se"].as_f64().unwrap() - se).abs() < 1e-9);
    assert!((w["p"].as_f64().unwrap() - p).abs() < 1e-9);
    let bad = bin(&["report", "--db", &db, "--measured", "aor_deg=1,2"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("METRIC=MEAN,SD,N"));
}

#[test]
fn regress_recovers_the_shape_planes_and_drops_a_constant_index() {
    use chart_support::shape::{GRAINS, SCATTER, plane, shape_fixture, value};
    let f = shape_fixture("regress");
    let db = db_arg(&f);
    let v = json(&[
        "report",
        "--db",
        &db,
        "--campaign",
        "shape-synth",
        "--regress",
        "aor_deg,aor_jgs_deg",
        "--format",
        "json",
    ]);
    assert_eq!(v["by"], serde_json::json!(["device"]));
    let list = v["regressions"].as_array().unwrap();
    assert_eq!(list.len(), 4, "two devices x two responses");
    for s in list {
        let (group, y) = (
            s["group"].as_str().unwrap(),
            s["response"].as_str().unwrap(),
        );
        let axi = group == "axisymmetric";
        assert_eq!(
            s["dropped"],
            serde_json::json!(["grain_flatness"]),
            "{group} {y}"
        );
        assert_eq!(s["runs"], if axi { 17 } else { 18 });
        assert_eq!(s["grains"], 6);
        assert_eq!(s["left_out"]["not_settled"], if axi { 1 } else { 0 });
        // The scatter sums to zero over each grain's seeds: the plane exactly.
        let fit = &s["fit"];
        let coef = fit["coefficients"].as_array().unwrap();
        let names: Vec<&str> = coef.iter().map(|c| c["name"].as_str().unwrap()).collect();
        assert_eq!(
            names,
            [
                "intercept",
                "grain_convexity",
                "grain_sphericity",
                "grain_elongation"
            ]
        );
        let (n, dof) = (if axi { 17.0 } else { 18.0 }, if axi { 13.0 } else { 14.0 });
        let t = StudentsT::new(0.0, 1.0, dof).unwrap().inverse_cdf(0.975);
        for (c, want) in coef.iter().zip(plane(axi, y)) {
            let (b, se) = (c["estimate"].as_f64().unwrap(), c["se"].as_f64().unwrap());
            assert!((b - want).abs() < 1e-9, "{group} {y}: {b} against {want}");
            assert!((c["hi"].as_f64().unwrap() - (b + t * se)).abs() < 1e-9);
            assert!((c["lo"].as_f64().unwrap() - (b - t * se)).abs() < 1e-9);
        }
        // RSS: each grain's seeds contribute 2 x (scale 0.3)²; R² = 1 - RSS / TSS.
        let scale = if y == "aor_deg" { 1.0 } else { 0.5 };
        let rss = 6.0 * 2.0 * (scale * SCATTER[2]).powi(2);
        let mut ys = Vec::new();
        for g in 0..GRAINS.len() {
            for k in 0..3 {
                if !(axi && g == 2 && k == 1) {
                    ys.push(value(axi, y, g, k));
                }
            }
        }
        let mean = ys.iter().sum::<f64>() / n;
        let tss: f64 = ys.iter().map(|v| (v - mean).powi(2)).sum();
        assert!((fit["r2"].as_f64().unwrap() - (1.0 - rss / tss)).abs() < 1e-9);
        let adj = 1.0 - (rss / tss) * (n - 1.0) / dof;
        assert!((fit["adj_r2"].as_f64().unwrap() - adj).abs() < 1e-9);
        assert!((fit["residual_std"].as_f64().unwrap() - (rss / dof).sqrt()).abs() < 1e-9);
        // Every grain's mean lies on the plane: each left-out grain is predicted exactly.
        let logo = &s["logo"];
        assert_eq!(logo["groups"].as_array().unwrap().len(), 6);
        assert_eq!(logo["groups"][0]["group"], "jgs-tetra");
        assert!(logo["rms"].as_f64().unwrap() < 1e-9, "{group} {y}");
    }
    // The table says the same, with the dropped index noted; an empty --on is the default.
    let o = bin(&[
        "report",
        "--db",
        &db,
        "--campaign",
        "shape-synth",
        "--regress",
        "aor_deg",
        "--on",
        "",
        "--format",
        "markdown",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for want in [
        "| plane-strain |  aor_deg |  grain_convexity |  10.0000 |",
        "logo_rms",
        "plane-strain, aor_deg: grain_flatness constant over the group's runs, dropped",
        "axisymmetric, aor_deg: left out: 1 not settled, 0 unstable, 0 failed",
        "leave-one-grain-out error (predicted - observed mean): jgs-tetra ",
    ] {
        assert!(text.contains(want), "{want}\n{text}");
    }
    // A predictor no run has, and a regression without a campaign, are refused.
    let o = bin(&[
        "report",
        "--db",
        &db,
        "--campaign",
        "shape-synth",
        "--regress",
        "aor_deg",
        "--on",
        "grain_convexity,grain_aspect_ratio",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no run has a number in the result column grain_aspect_ratio"),
        "{err}"
    );
    let o = bin(&["report", "--db", &db, "--regress", "aor_deg"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--regress needs --campaign C"));
}
