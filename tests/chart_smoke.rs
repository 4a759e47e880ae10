//! Every chart kind renders from a small database (and a saved state) to PNG and SVG: the
//! files are valid, of the asked size, not blank, and say the runs per point and the runs
//! left out.

mod chart_support;

use chart_support::{Fixture, bin, db_arg, fixture, path_str};
use std::path::Path;

/// Width and height from a PNG's IHDR, after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// Variance of the grey level and the fraction of pixels that are not white.
fn ink(path: &Path) -> (f64, f64) {
    let img = image::open(path).unwrap().to_luma8();
    let px: Vec<f64> = img.pixels().map(|p| f64::from(p.0[0])).collect();
    let mean = px.iter().sum::<f64>() / px.len() as f64;
    let var = px.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / px.len() as f64;
    let dark = px.iter().filter(|v| **v < 250.0).count() as f64 / px.len() as f64;
    (var, dark)
}

fn check_svg(path: &Path, size: (u32, u32)) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.find("<svg").expect("an <svg> element");
    assert!(text[..start].trim().is_empty() || text[..start].trim_start().starts_with("<?xml"));
    assert!(text.trim_end().ends_with("</svg>"), "closed");
    let head = &text[start..text[start..].find('>').unwrap() + start];
    assert!(head.contains(&format!("width=\"{}\"", size.0)), "{head}");
    assert!(head.contains(&format!("height=\"{}\"", size.1)), "{head}");
    assert_eq!(
        text.matches("<text").count(),
        text.matches("</text>").count()
    );
    assert!(text.matches("<text").count() > 10, "axis labels and ticks");
    assert!(text.contains("<polyline") || text.contains("<circle") || text.contains("<rect"));
    text
}

fn render(f: &Fixture, args: &[&str], name: &str, size: (u32, u32)) -> String {
    let mut svg = String::new();
    for ext in ["png", "svg"] {
        let out = f.dir.join(format!("{name}.{ext}"));
        let mut full: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        full.extend(["-o".into(), path_str(&out)]);
        let o = bin(&full.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let bytes = std::fs::read(&out).unwrap();
        if ext == "png" {
            assert_eq!(png_size(&bytes), size, "{name}");
            let (var, dark) = ink(&out);
            assert!(var > 100.0, "{name}: grey variance {var}");
            assert!(dark > 0.01 && dark < 0.6, "{name}: ink fraction {dark}");
        } else {
            svg = check_svg(&out, size);
        }
    }
    svg
}

#[test]
fn every_kind_renders_to_png_and_svg() {
    let f = fixture("smoke");
    let db = db_arg(&f);
    let state = path_str(&f.state);
    let one = (1000, 700);
    let two = (1000, 1150);
    let c = ["--db", db.as_str(), "--campaign", "synth"];
    let with = |kind: &str, extra: &[&'static str]| -> Vec<String> {
        let mut v = vec!["chart".to_string(), kind.to_string()];
        v.extend(c.iter().map(|s| s.to_string()));
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let s = |v: &[String]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let run = |v: Vec<String>, name: &str, size| {
        let args: Vec<&str> = v.iter().map(String::as_str).collect();
        render(&f, &args, name, size)
    };
    let param = run(
        s(&with(
            "param",
            &["--x", "wall_speed_factor", "--y", "aor_deg"],
        )),
        "param",
        two,
    );
    // 48 jobs: one failed, one not settled; the other points have 3 runs, the last
    // axisymmetric group 1 (so n is also written beside the points).
    assert!(
        param.contains("left out: 1 not settled, 0 unstable, 1 failed"),
        "param footer"
    );
    assert!(param.contains("n = 1–3 runs per point"), "param n");
    assert!(param.contains("n=1"), "uneven n beside the point");
    let size = run(s(&with("size", &[])), "size", two);
    assert!(
        size.contains("α(∞) ="),
        "the fit's extrapolation in the legend"
    );
    run(s(&with("hist", &["--y", "aor_deg"])), "hist", one);
    let trade = run(
        s(&with("tradeoff", &["--x", "wall_speed_factor"])),
        "tradeoff",
        one,
    );
    assert!(
        trade.contains("faithful setting ± 1 std"),
        "the band's legend"
    );
    assert!(
        trade.contains("\n1000\n") && trade.contains("\n10000\n"),
        "point labels"
    );
    run(
        s(&with(
            "tradeoff",
            &["--x", "n_part", "--deviation", "--faithful", "80"],
        )),
        "tradeoff-dev",
        one,
    );
    // One column per series (device and wall speed): four.
    let stability = run(
        s(&with("stability", &["--x", "n_part"])),
        "stability",
        (4000, 2020),
    );
    assert!(
        stability.contains("not counted in the means: 1 not settled, 0 unstable, 1 failed"),
        "stability footer"
    );
    assert!(
        stability.contains("ended: not settled"),
        "the failure's reason"
    );
    assert!(
        stability.contains("wall time per run, mean of the settled runs"),
        "the cost axis"
    );
    let states = run(s(&with("states", &["--csl", "0.9,0.1,0.5"])), "states", two);
    assert!(states.contains("CSL e = 0.9"), "the critical-state line");
    let state_args = |kind: &str| {
        vec![
            "chart".to_string(),
            kind.into(),
            "--state".into(),
            state.clone(),
        ]
    };
    run(state_args("window"), "window", one);
    let sub = run(
        [
            state_args("subvolume"),
            vec!["--n-mc".into(), "10,100".into()],
        ]
        .concat(),
        "subvolume",
        one,
    );
    assert!(
        sub.contains("tetrahedra, N_mc = 100"),
        "the tetrahedra line"
    );
    // The size flags are honoured.
    let small = f.dir.join("small.png");
    let o = bin(&[
        "chart",
        "hist",
        "--db",
        &db,
        "--campaign",
        "synth",
        "-o",
        &path_str(&small),
        "--width",
        "640",
        "--height",
        "480",
    ]);
    assert!(o.status.success());
    assert_eq!(png_size(&std::fs::read(&small).unwrap()), (640, 480));
}

#[test]
fn bad_requests_say_what_is_wrong() {
    let f = fixture("errors");
    let db = db_arg(&f);
    let out = path_str(&f.dir.join("x.pdf"));
    let o = bin(&[
        "chart",
        "hist",
        "--db",
        &db,
        "--campaign",
        "synth",
        "-o",
        &out,
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("use .png or .svg"));
    let png = path_str(&f.dir.join("x.png"));
    let o = bin(&[
        "chart",
        "hist",
        "--db",
        &db,
        "--campaign",
        "nope",
        "-o",
        &png,
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("known campaigns are synth"));
    let o = bin(&[
        "chart",
        "param",
        "--db",
        &db,
        "--campaign",
        "synth",
        "--x",
        "rho",
        "--y",
        "bogus",
        "-o",
        &png,
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown metric \"bogus\""));
}

#[test]
fn shape_chart_draws_a_mark_per_grain_and_labels_the_study_grain() {
    use aor_campaign::report::chart::{Layer, shape};
    use aor_campaign::store::Store;
    use chart_support::shape::{FLATNESS, GRAINS, shape_fixture};
    let f = shape_fixture("chart");
    let db = db_arg(&f);
    // Convexity, sphericity and elongation vary (three rows), flatness does not.
    let size = (3000, 3 * 400 + 260);
    let args = ["chart", "shape", "--db", &db, "--campaign", "shape-synth"];
    let svg = render(&f, &args, "shape", size);
    for want in [
        "jgs-tetra",
        &format!("not drawn, constant over the campaign: grain_flatness = {FLATNESS}"),
        "plane-strain: jgs-tetra 3, sphere 3, flake 3, rod 3, blob 3, chip 3;",
        "axisymmetric: jgs-tetra 3, sphere 3, flake 2,",
        "α: plane-strain R² =",
    ] {
        assert!(svg.contains(want), "{want}");
    }
    let (c, rows) =
        aor_campaign::report::campaign_rows(&Store::open(&f.db).unwrap(), "shape-synth").unwrap();
    let fig = shape::figure(&c, &rows);
    assert_eq!((fig.columns, fig.panels.len(), fig.size), (3, 9, size));
    for (p, panel) in fig.panels.iter().enumerate() {
        assert_eq!(panel.layers.len(), 2, "one series per device");
        for layer in &panel.layers {
            let Layer::Marks { marks, .. } = layer else {
                panic!("marks")
            };
            assert_eq!(marks.len(), GRAINS.len(), "panel {p}: a mark per grain");
            let labelled: Vec<_> = marks.iter().filter(|m| m.label.is_some()).collect();
            assert_eq!(labelled.len(), 1, "panel {p}");
            assert_eq!(labelled[0].label.as_deref(), Some("jgs-tetra"));
            // Row 0 is convexity: the study grain's mark sits at its index.
            if p < 3 {
                assert_eq!(labelled[0].x, GRAINS[0].1);
            }
        }
    }
}
