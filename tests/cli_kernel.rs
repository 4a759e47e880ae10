//! The kernel's commands as a user sees them: `verify --json` and `shape --json`.

use std::process::Command;

fn aor(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn verify_json_has_the_documented_fields_and_exit_code() {
    let out = aor(&["verify", "--json", "--only", "clump-volume"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON array");
    let row = &rows.as_array().expect("array")[0];
    for field in ["case", "expected", "measured", "tolerance", "pass"] {
        assert!(row.get(field).is_some(), "missing `{field}` in {row}");
    }
    assert_eq!(row["case"], "clump-volume");
    assert_eq!(row["pass"], true);
}

#[test]
fn verify_rejects_an_unknown_case_by_name() {
    let out = aor(&["verify", "--only", "no-such-case"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no-such-case") && err.contains("clump-volume"),
        "{err}"
    );
}

#[test]
fn shape_json_matches_the_reference_values() {
    let out = aor(&["shape", "jgs-tetra", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON object");
    // Reference values of docs/physics.md#the-grain; 0.5 % for mass properties, 1 % for the
    // descriptors.
    let close = |field: &str, expected: f64, tol: f64| {
        let got = v[field]
            .as_f64()
            .unwrap_or_else(|| panic!("`{field}` in {v}"));
        assert!(
            (got - expected).abs() <= tol * expected,
            "{field}: {got} vs {expected}"
        );
    };
    close("volume", 3.3304e-7, 5e-3);
    close("surface_area", 2.491e-4, 1e-2);
    close("convexity", 0.9488, 1e-2);
    close("sphericity", 0.9328, 1e-2);
    let inertia = v["inertia_per_density"].as_array().expect("3x3");
    assert_eq!(inertia.len(), 3);
    let diag = inertia[1].as_array().expect("row")[1]
        .as_f64()
        .expect("number");
    assert!((diag - 2.584e-12).abs() <= 5e-3 * 2.584e-12);
    // docs/physics.md#shape-indices: the cube of side 2a/sqrt(3) + 2 r_s, to 1e-9.
    let side = 2.0 * 1.899e-3 / 3f64.sqrt() + 2.0 * 3.101e-3;
    let dims = v["box_dims"].as_array().expect("three sides");
    assert_eq!(dims.len(), 3);
    for d in dims {
        let d = d.as_f64().expect("number");
        assert!((d - side).abs() <= 1e-9 * side, "box side {d} vs {side}");
    }
    for field in ["elongation", "flatness", "aspect_ratio"] {
        close(field, 1.0, 1e-9);
    }
    let unknown = aor(&["shape", "cube"]);
    assert!(!unknown.status.success());
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("unknown grain \"cube\""));
}

#[test]
fn shape_reads_a_grain_file() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/grains/dimer-long.json");
    let out = aor(&["shape", file, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON object");
    assert_eq!(v["name"], "dimer-long");
    assert_eq!(v["members"], 2);
    assert_eq!(v["hash"].as_str().map(str::len), Some(16));
    // Two unit spheres 1.6 apart: a box 3.6 x 2 x 2, elongation 2 / 3.6, to 1e-9.
    let e = v["elongation"].as_f64().expect("elongation");
    assert!((e - 2.0 / 3.6).abs() < 1e-9, "{e}");
    assert!((v["volume"].as_f64().expect("volume") - 3.3304e-7).abs() < 1e-15);
    let missing = aor(&["shape", "no-such-grain.json"]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no-such-grain.json"));
}

#[test]
fn a_reader_that_stops_early_ends_the_program_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    // The reader's end is closed before the program prints: its first write meets a
    // closed pipe, as under `aor-campaign shape jgs-tetra --json | head -0`.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(["shape", "jgs-tetra", "--json"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.is_empty(), "nothing on stderr, no panic: {err}");
    assert_eq!(
        out.status.signal(),
        Some(13),
        "ended by SIGPIPE, as grep is"
    );
}
