//! Grains as data: the shipped grain files, the study's grain written as a file, and runs of
//! other grains whose every grain-dependent quantity is checked against the grain itself.

use aor_campaign::dem::ClumpTemplate;
use aor_campaign::measure::read_state;
use aor_campaign::run::{Job, RunOptions, RunResult, WallSpeedFactor, run_job};
use aor_campaign::scene::grain::{Grain, GrainSpec, Model, read_grain_file};
use aor_campaign::scene::{DeviceGeometry, DeviceKind, RunStatus};
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn grain_file(name: &str) -> GrainSpec {
    read_grain_file(&repo(&format!("grains/{name}.json")), name).expect("a shipped grain")
}

/// The template's numbers as bits, for comparisons that must be exact.
fn bits(t: &ClumpTemplate) -> Vec<u64> {
    let mut out = vec![t.volume.to_bits(), t.bounding_radius.to_bits()];
    for m in &t.members {
        out.extend(m.offset.iter().map(|c| c.to_bits()));
        out.push(m.radius.to_bits());
    }
    out.extend(t.principal_inertia_per_density.iter().map(|c| c.to_bits()));
    out.extend(t.inertia_per_density.iter().map(|c| c.to_bits()));
    out.extend(t.center_of_mass.iter().map(|c| c.to_bits()));
    out
}

#[test]
fn the_studys_grain_as_a_file_is_the_built_in_bit_for_bit() {
    let file = Grain::resolve(Some(&grain_file("jgs-tetra")), Model::Clump).unwrap();
    let built_in = Grain::default_of(Model::Clump);
    assert_eq!(bits(file.template()), bits(built_in.template()));
    assert_eq!(bits(built_in.template()), bits(&ClumpTemplate::jgs_tetra()));
    assert_eq!(file.hash(), built_in.hash());
    assert_ne!(
        file.hash(),
        Grain::resolve(Some(&grain_file("tetra-spread")), Model::Clump)
            .unwrap()
            .hash()
    );
}

/// Every shipped grain resolves; those sized to the study's volume have it (the union's
/// integration converges to 1e-6 and more, so 1e-4 leaves margin); the shape series'
/// grains are connected and each one's indices come out in [0, 1].
#[test]
fn every_shipped_grain_resolves_at_its_volume() {
    let study = ClumpTemplate::jgs_tetra().volume;
    for entry in std::fs::read_dir(repo("grains")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let spec = read_grain_file(&path, &name).unwrap();
        let grain = Grain::resolve(Some(&spec), Model::Clump).unwrap();
        let v = grain.volume();
        assert!(
            (v - 3.3304e-7).abs() < 1e-4 * 3.3304e-7 || (v - study).abs() < 1e-12 * study,
            "{name}: volume {v}"
        );
        let i = grain.indices().unwrap();
        for x in [i.convexity, i.sphericity, i.elongation, i.flatness] {
            assert!(x > 0.0 && x <= 1.0 + 1e-9, "{name}: {i:?}");
        }
    }
}

fn small_job(device: DeviceKind, grain: GrainSpec) -> Job {
    let mut job = Job::new(device);
    job.grain = Some(grain);
    job.n_part = Some(120);
    job.seed = 3;
    job.rho = 10_000.0;
    job.wall_speed_factor = WallSpeedFactor::Factor(if device == DeviceKind::PlaneStrain {
        1e4
    } else {
        10.0
    });
    job
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aor-grain-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `job` and checks that each grain-dependent quantity of the run comes from its
/// grain: the time step, the overlap limit, the record of the grain, `N_side`, and the
/// measurements' picture of the final heap (the grain diameter that sizes the surface grid,
/// the fit window and the loss rules; each body's volume and spheres for the void ratios
/// and the JGS method).
fn check_run_reads_its_grain(job: &Job, what: &str) -> RunResult {
    let (filled, _) = job.filled().unwrap();
    let grain = filled.grain();
    let dir = temp_dir(what);
    let state = dir.join("end.json");
    let r = run_job(
        &filled,
        &RunOptions {
            save_state: Some(state.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Settled, "{what}: {:?}", r.diagnostics);
    let v = grain.volume();
    assert_eq!(
        r.t_ref_s,
        (job.rho * v / filled.contact.kn).sqrt(),
        "{what}"
    );
    assert_eq!(r.grain_volume, Some(v));
    assert_eq!(r.grain_name.as_deref(), Some(grain.name()));
    assert_eq!(r.grain_hash.as_deref(), Some(grain.hash()));
    assert_eq!(r.grain_members, Some(grain.template().members.len()));
    assert_eq!(
        r.grain_elongation,
        Some(grain.indices().unwrap().elongation)
    );
    // The free-fall overlap with this grain's mass and smallest member radius.
    let free_fall = aor_campaign::scene::free_fall_overlap(
        &aor_campaign::scene::GrainMix::single(grain.clone()),
        job.rho,
        &filled.contact.model(),
        &filled.device_geometry(),
        filled.n_part(),
    );
    assert_eq!(r.diagnostics.overlap_limit, Some(free_fall.clamp(0.3, 1.0)));
    if let (Some(n_side), Some(e0)) = (
        r.n_side,
        r.measurements
            .void_ratio_initial_reference
            .or(r.measurements.void_ratio_initial),
    ) {
        let l = match filled.device_geometry() {
            DeviceGeometry::PlaneStrain { l_par, .. } => l_par,
            DeviceGeometry::Axisymmetric { r_cyl, .. } => r_cyl,
        };
        assert_eq!(n_side, l / (v * (1.0 + e0)).cbrt(), "{what}");
    }
    let snap = read_state(&state).unwrap();
    assert_eq!(snap.grain_diameter, 2.0 * grain.circumscribed_radius());
    assert_eq!(snap.bodies.len(), r.remaining_particles);
    let radii: Vec<f64> = grain.template().members.iter().map(|m| m.radius).collect();
    for b in &snap.bodies {
        assert_eq!(b.volume, v);
        let got: Vec<f64> = b.spheres.iter().map(|s| s.radius).collect();
        assert_eq!(got, radii);
    }
    assert!(r.measurements.aor_deg.is_some() && r.measurements.aor_jgs_deg.is_some());
    assert!(r.measurements.void_ratio_initial.unwrap() > 0.2);
    let _ = std::fs::remove_dir_all(&dir);
    r
}

#[test]
fn a_dimer_runs_on_both_devices_from_its_own_grain() {
    for device in [DeviceKind::PlaneStrain, DeviceKind::Axisymmetric] {
        let job = small_job(device, grain_file("dimer-long"));
        let r = check_run_reads_its_grain(&job, &format!("dimer-{}", device.name()));
        assert_eq!(r.grain_members, Some(2));
        assert!(
            r.grain_elongation.unwrap() < 0.6,
            "{:?}",
            r.grain_elongation
        );
    }
}

#[test]
fn a_single_sphere_runs_on_both_devices_from_its_own_grain() {
    for device in [DeviceKind::PlaneStrain, DeviceKind::Axisymmetric] {
        let job = small_job(device, grain_file("sphere-v"));
        let r = check_run_reads_its_grain(&job, &format!("sphere-{}", device.name()));
        assert_eq!(r.grain_members, Some(1));
        assert!((r.grain_elongation.unwrap() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn a_grain_of_the_wrong_model_or_a_bad_grain_is_refused_by_name() {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.grain = Some(GrainSpec::BuiltIn("jgs-tetra-pp".into()));
    let e = job.filled().unwrap_err();
    assert!(e.contains("set \"model\": \"potential\""), "{e}");
    job.model = Model::Potential;
    job.contact.damping = aor_campaign::dem::DampingRecipe::Ratio;
    job.filled().unwrap();
    let bad = serde_json::json!({"device": "plane-strain", "grain": {"name": "neg", "spheres": [[0, 0, 0, -1e-3]]}});
    let e = Job::from_json(&bad.to_string())
        .unwrap()
        .filled()
        .unwrap_err();
    assert!(e.contains("grain \"neg\"") && e.contains("radius"), "{e}");
}

#[test]
fn a_job_file_names_its_grain_file_beside_it() {
    let dir = temp_dir("job-file");
    std::fs::write(
        dir.join("g.json"),
        r#"{"spheres": [[0, 0, -0.001, 0.002], [0, 0, 0.001, 0.002]]}"#,
    )
    .unwrap();
    let job =
        Job::from_json_beside(r#"{"device": "plane-strain", "grain": "g.json"}"#, &dir).unwrap();
    assert_eq!(job.grain().name(), "g");
    assert_eq!(job.grain().template().members.len(), 2);
    let e = Job::from_json(r#"{"device": "plane-strain", "grain": "g.json"}"#).unwrap_err();
    assert!(
        e.contains("is read when its campaign or job file is"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
