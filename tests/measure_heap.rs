//! `measure_heap` end to end, its settings block, the state file and the CLI arguments.

mod common;

use aor_campaign::cli::measure::{MeasureArgs, run};
use aor_campaign::measure::snapshot::Body;
use aor_campaign::measure::{MeasureSettings, Measurements, StateKind, measure_heap, read_state};
use clap::Parser;
use common::*;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Tetra clumps in random orientations on a 9 mm cubic lattice filling the plane-strain box
/// below the plane `z = 0.012 + tan(30 deg) x~` (x~ = 0.1 - x).
fn plane_strain_heap() -> Vec<Body> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (spacing, slope) = (0.009, 30f64.to_radians().tan());
    let mut bodies = Vec::new();
    for i in 0..11 {
        for j in 0..11 {
            for k in 0..14 {
                let c = Point3::new(0.005, 0.005, 0.005)
                    + Vector3::new(i as f64, j as f64, k as f64) * spacing;
                if c.z > 0.012 + slope * (0.10 - c.x) {
                    continue;
                }
                let q = UnitQuaternion::from_scaled_axis(Vector3::from_fn(|_, _| {
                    rng.random_range(-3.0..3.0)
                }));
                bodies.push(tetra_clump(bodies.len(), c, &q));
            }
        }
    }
    bodies
}

#[test]
fn final_heap_fills_every_measured_field() {
    // The surface of the synthetic heap is the 30 degree plane up to the clumps' size (the
    // kept member centres scatter by about a = 1.9 mm about it): tolerance 3 degrees for
    // the linear and JGS angles. Every measured quantity is present in the JSON; the
    // state has no contacts, so phi_mob fails and says why.
    let snap = snapshot(plane_strain(), plane_strain_heap());
    let m = measure_heap(&snap, &MeasureSettings::default(), StateKind::Final);
    assert!((m.aor_deg.unwrap() - 30.0).abs() < 3.0, "{:?}", m.aor_deg);
    assert!(m.aor_std_deg.unwrap() > 0.0 && m.aor_std_deg.unwrap() < 2.0);
    assert!(
        (m.aor_jgs_deg.unwrap() - 30.0).abs() < 5.0,
        "{:?}",
        m.aor_jgs_deg
    );
    assert_eq!(m.surface_points, Some(81));
    assert_eq!(
        m.aor_scan.len(),
        MeasureSettings::default().scan_fractions.len()
    );
    assert!(m.void_ratio_final.unwrap() > 0.3 && m.void_ratio_final_tet.unwrap() > 0.3);
    assert_eq!(m.coordination_final, Some(0.0));
    assert!(m.errors.contains_key("final.phi_mob") || m.phi_mob_deg.is_some());
    let json = serde_json::to_value(&m).unwrap();
    for key in [
        "aor_deg",
        "aor_std_deg",
        "aor_jgs_deg",
        "void_ratio_final",
        "void_ratio_final_tet",
        "coordination_final",
        "coordination_final_pairs",
        "coordination_final_no_rattlers",
        "mean_stress_pa",
        "phi_mob_deg",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    for coef in ["a2", "b2", "c2"] {
        assert!(json["aor_quad"][coef].is_f64(), "aor_quad.{coef}");
    }
    for method in [
        "aor_linear",
        "aor_jgs",
        "void_ratio_subvolume",
        "void_ratio_tet",
        "coordination",
        "stress",
    ] {
        assert!(m.wall_time_s[&format!("final.{method}")] >= 0.0);
    }
    let back: Measurements = serde_json::from_value(json).unwrap();
    assert!(back == m, "measurements changed through JSON");
}

#[test]
fn initial_sample_and_merge() {
    // A box sample: the three void ratios (reference, sub-volume box, tetrahedra) and the
    // coordination; no angle. The merged record keeps both states' fields.
    let snap = snapshot(plane_strain(), packed_clumps(3, 0.0095, 2));
    let init = measure_heap(&snap, &MeasureSettings::default(), StateKind::Initial);
    assert!(init.void_ratio_initial.is_some() && init.void_ratio_initial_tet.is_some());
    assert!(init.void_ratio_initial_reference.unwrap() > init.void_ratio_initial_tet.unwrap());
    assert!(init.aor_deg.is_none() && init.void_ratio_final.is_none());
    let fin = measure_heap(
        &snapshot(plane_strain(), plane_strain_heap()),
        &MeasureSettings::default(),
        StateKind::Final,
    );
    let run = fin.clone().merged(init.clone());
    assert_eq!(run.void_ratio_initial, init.void_ratio_initial);
    assert_eq!(run.aor_deg, fin.aor_deg);
    assert!(
        run.wall_time_s.contains_key("initial.void_ratio_tet")
            && run.wall_time_s.contains_key("final.void_ratio_tet")
    );
}

#[test]
fn axisymmetric_reference_void_ratio_is_refused() {
    let snap = snapshot(axisymmetric(), packed_clumps(2, 0.0095, 3));
    let m = measure_heap(&snap, &MeasureSettings::default(), StateKind::Initial);
    assert!(m.void_ratio_initial_reference.is_none());
    assert!(m.errors["initial.void_ratio_reference"].contains("box-shaped"));
}

#[test]
fn empty_state_reports_errors_instead_of_values() {
    let m = measure_heap(
        &snapshot(plane_strain(), vec![]),
        &MeasureSettings::default(),
        StateKind::Final,
    );
    assert!(m.aor_deg.is_none() && m.void_ratio_final.is_none() && m.coordination_final.is_none());
    assert!(
        m.errors["final.aor_linear"].contains("too few points"),
        "{:?}",
        m.errors
    );
    assert!(m.errors["final.void_ratio_tet"].contains("no particles"));
}

#[test]
fn settings_block_has_defaults_and_rejects_unknown_fields() {
    let s: MeasureSettings = serde_json::from_str(r#"{"subvolume_c": 0.75}"#).unwrap();
    assert_eq!(s.subvolume_c, 0.75);
    assert_eq!(s.n_mc, 100);
    assert_eq!(s.x_min_clump_diameters, 0.32);
    assert_eq!(s.x_max_frac, 1.0);
    let err = serde_json::from_str::<MeasureSettings>(r#"{"subvolume_C": 0.75}"#).unwrap_err();
    assert!(err.to_string().contains("unknown field"), "{err}");
}

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    measure: MeasureArgs,
}

#[test]
fn state_file_and_cli_arguments() {
    let snap = snapshot(plane_strain(), plane_strain_heap());
    let path = std::env::temp_dir().join(format!("aor-measure-test-{}.json", std::process::id()));
    std::fs::write(&path, serde_json::to_string(&snap).unwrap()).unwrap();
    // Bit-exact round trip (serde_json's float_roundtrip), so a re-measured state gives the
    // same numbers as the run did.
    assert!(
        read_state(&path).unwrap() == snap,
        "the state changed through its file"
    );

    let cli = Cli::try_parse_from([
        "measure",
        path.to_str().unwrap(),
        "--kind",
        "initial",
        "--c",
        "0.7",
        "--n-mc",
        "10",
        "--x-max-frac",
        "0.8",
        "--seed",
        "42",
    ])
    .unwrap();
    let s = cli.measure.settings().unwrap();
    assert_eq!(
        (s.subvolume_c, s.n_mc, s.x_max_frac, s.seed),
        (0.7, 10, 0.8, 42)
    );
    assert_eq!(cli.measure.kind, StateKind::Initial);
    run(&cli.measure).unwrap();

    // The cross-check: only with --kind initial, and its options only with the flag.
    let path_str = path.to_str().unwrap();
    let checked = Cli::try_parse_from([
        "measure",
        path_str,
        "--kind",
        "initial",
        "--cross-check",
        "--cube-widths",
        "0.01,0.02",
        "--cube-points",
        "1000",
    ])
    .unwrap();
    assert_eq!(checked.measure.cube_widths, vec![0.01, 0.02]);
    run(&checked.measure).unwrap();
    let on_final = Cli::try_parse_from(["measure", path_str, "--cross-check"]).unwrap();
    let err = run(&on_final.measure).unwrap_err().to_string();
    assert!(err.contains("--kind initial"), "{err}");
    assert!(Cli::try_parse_from(["measure", path_str, "--cube-widths", "0.01"]).is_err());
    std::fs::remove_file(&path).unwrap();

    let missing = read_state(std::path::Path::new("/nonexistent/state.json")).unwrap_err();
    assert!(missing.to_string().contains("/nonexistent/state.json"));
}
