//! Complete small runs of both devices: generation, collapse, repose, measurements.
//! Reduced boxes (150 grains) keep each run to a few seconds in `cargo test --release`.

use aor_campaign::dem::split::finest_on;
use aor_campaign::measure::{MeasureSettings, StateKind, measure_heap, read_state};
use aor_campaign::run::{Job, RunOptions, RunResult, WallSpeedFactor, run_job};
use aor_campaign::scene::{DeviceKind, RunStatus};
use std::path::PathBuf;

fn small_job(device: DeviceKind, factor: f64) -> Job {
    let mut job = Job::new(device);
    job.n_part = Some(150);
    job.seed = 1;
    job.rho = 10_000.0;
    job.wall_speed_factor = WallSpeedFactor::Factor(factor);
    job
}

fn run(job: &Job) -> RunResult {
    run_job(job, &RunOptions::default()).expect("the job runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aor-scene-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn assert_heap(r: &RunResult) {
    assert_eq!(r.status, RunStatus::Settled, "{:?}", r.diagnostics);
    assert_eq!(
        r.initial_particles,
        r.remaining_particles + r.lost_particles
    );
    assert!(r.lost_particles > 0, "no grain was lost");
    assert!(r.remaining_particles > 0, "every grain was lost");
    assert!(r.heap_formed);
    let aor = r.measurements.aor_deg.expect("an angle");
    // A heap of these grains stands between the generation friction's small angles and
    // the steepest JGS values (the study: about 30-40 degrees).
    assert!(aor > 10.0 && aor < 60.0, "aor {aor}");
    assert!(r.measurements.aor_jgs_deg.unwrap() > 10.0);
    assert!(r.measurements.void_ratio_initial.unwrap() > 0.3);
    assert!(r.steps_generation > 0 && r.steps_collapse > 0);
    assert!(r.cundall_number > 0.0);
    // The stability record: overlaps well inside the 0.3 limit at the default step, and an
    // energy balance inside the 10 % the check allows.
    let d = &r.diagnostics;
    for o in [d.peak_overlap_generation, d.peak_overlap_collapse] {
        let o = o.expect("recorded");
        assert!(o > 0.0 && o < 0.3, "peak overlap {o}");
    }
    for e in [d.energy_error_generation, d.energy_error_end] {
        let e = e.expect("recorded");
        assert!(e.is_finite() && e < 0.1, "energy error {e}");
    }
}

#[test]
fn small_plane_strain_run_settles_into_a_heap() {
    let r = run(&small_job(DeviceKind::PlaneStrain, 1e4));
    assert_heap(&r);
    // The plate was lifted clear of every grain and removed.
    assert!(r.diagnostics.wall_removed);
    assert_eq!(
        r.initial_particles, 150,
        "the whole settled cloud fits the box"
    );
}

#[test]
fn small_axisymmetric_run_settles_into_a_heap() {
    let r = run(&small_job(DeviceKind::Axisymmetric, 10.0));
    assert_heap(&r);
    // The cylinder went down to the 1 cm rim and stopped there.
    let g = r.job.geometry.clone();
    let travel = g.h_cyl.unwrap() - g.rim_height.unwrap();
    assert!((r.diagnostics.wall_travel_m.unwrap() - travel).abs() < 1e-9);
    assert!(!r.diagnostics.wall_removed);
    // The wall took travel / (10 V_cyl) of simulated time.
    let t_wall = travel / (10.0 * 6.67e-4);
    let finished = r.diagnostics.wall_finished_at_s.unwrap();
    assert!(
        (finished - t_wall).abs() < 2.0 * r.dt,
        "{finished} vs {t_wall}"
    );
}

#[test]
fn a_cache_hit_gives_the_fresh_run_identically() {
    let dir = temp_dir("cache");
    let job = small_job(DeviceKind::PlaneStrain, 1e4);
    let options = RunOptions {
        cache_dir: Some(dir.clone()),
        ..RunOptions::default()
    };
    let fresh = run_job(&job, &options).unwrap();
    let hit = run_job(&job, &options).unwrap();
    assert!(!fresh.sample_from_cache);
    assert!(hit.sample_from_cache);
    assert_eq!(fresh.sample_file, hit.sample_file);
    assert!(std::path::Path::new(fresh.sample_file.as_ref().unwrap()).exists());
    assert_eq!(fresh.physics(), hit.physics());
    // Without a cache at all the run is the same too.
    assert_eq!(fresh.physics(), run(&job).physics());
    // Another seed is another key: a second file.
    let mut other = job.clone();
    other.seed = 2;
    let r2 = run_job(&other, &options).unwrap();
    assert!(!r2.sample_from_cache);
    assert_ne!(r2.sample_file, fresh.sample_file);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_wall_that_never_opens_keeps_the_box() {
    let mut job = small_job(DeviceKind::PlaneStrain, 1e4);
    job.geometry.wall_travel = Some(0.0);
    let r = run(&job);
    assert_eq!(r.status, RunStatus::Settled);
    assert_eq!(r.lost_particles, 0);
    assert_eq!(r.remaining_particles, r.initial_particles);
    assert!(!r.heap_formed);
    assert_eq!(r.diagnostics.wall_travel_m, Some(0.0));
    assert!(
        r.notes.iter().any(|n| n.contains("never opened")),
        "{:?}",
        r.notes
    );
    // No heap, no angle: said in the result, and the measurements that do apply are there.
    let m = &r.measurements;
    assert_eq!(m.aor_deg, None);
    assert_eq!(m.aor_jgs_deg, None);
    assert!(m.errors["final.aor"].contains("never opened"));
    assert!(m.coordination_final.unwrap() > 2.0);
    assert!(m.void_ratio_initial.is_some());
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let job = small_job(DeviceKind::PlaneStrain, 1e4);
    // Every loop split, so that a difference between 1 and 2 threads could show (a small
    // scene's loops would not split in sized pieces).
    let in_pool = |threads| finest_on(threads, || run(&job).physics()).unwrap();
    assert_eq!(in_pool(1), in_pool(2));
}

#[test]
fn a_too_large_time_step_ends_unstable_and_unmeasured() {
    let mut job = small_job(DeviceKind::PlaneStrain, 1e4);
    job.dt_fraction = Some(5.0);
    let r = run(&job);
    assert_eq!(r.status, RunStatus::Unstable);
    assert!(r.diagnostics.unstable_reason.is_some());
    assert!(r.measurements.aor_deg.is_none());
    assert!(r.warnings.iter().any(|w| w.contains("dt_fraction")));
    // What it saw up to the stop is kept: the overlap that stopped it, or the energy.
    let d = &r.diagnostics;
    let reason = d.unstable_reason.as_deref().unwrap();
    let overlap = d.peak_overlap_generation.expect("recorded at the stop");
    assert!(
        (reason.contains("overlap") && overlap > 0.3)
            || (reason.contains("energy") && d.energy_error_generation.unwrap() > 0.1),
        "{reason}: overlap {overlap}, energy {:?}",
        d.energy_error_generation
    );
}

#[test]
fn the_energy_check_can_be_left_to_the_overlap_limit() {
    // At 0.8 t_ref the energy check stops this run; with it off, the same run goes on
    // until the overlap limit stops it, or ends.
    let mut job = small_job(DeviceKind::PlaneStrain, 1e4);
    job.dt_fraction = Some(0.8);
    let checked = run(&job);
    job.stability.energy_growth_tolerance = None;
    let relaxed = run(&job);
    let reason = |r: &RunResult| r.diagnostics.unstable_reason.clone().unwrap_or_default();
    assert!(
        !reason(&relaxed).contains("energy"),
        "the energy check is off: {}",
        reason(&relaxed)
    );
    if reason(&checked).contains("energy") {
        // How far a run got: its phase, then the step it stopped at (none: it ended).
        let reached = |r: &RunResult| {
            let d = &r.diagnostics;
            (d.phase == "collapse", d.unstable_step.unwrap_or(u64::MAX))
        };
        assert!(
            reached(&relaxed) > reached(&checked),
            "{:?} against {:?}",
            relaxed.diagnostics,
            checked.diagnostics
        );
    }
}

#[test]
fn a_heap_still_moving_at_the_time_limit_is_not_settled() {
    let mut job = small_job(DeviceKind::PlaneStrain, 1e4);
    job.stop.repose_min_time_s = 0.0;
    job.stop.repose_max_time_s = 0.0;
    let r = run(&job);
    assert_eq!(r.status, RunStatus::NotSettled);
    assert!(
        r.measurements.aor_deg.is_none(),
        "no angle for a moving heap"
    );
    assert!(r.diagnostics.ke_ratio.unwrap() > job.stop.repose_ke_ratio);
    assert!(r.notes.iter().any(|n| n.contains("not settled")));
}

#[test]
fn a_sample_still_falling_at_the_generation_limit_is_not_settled_with_its_record() {
    let mut job = small_job(DeviceKind::PlaneStrain, 1e4);
    job.stop.generation_min_time_s = 0.0;
    job.stop.generation_max_time_s = 0.05;
    let r = run(&job);
    assert_eq!(r.status, RunStatus::NotSettled);
    assert_eq!(r.steps_collapse, 0, "no collapse after an unsettled sample");
    // What the generation saw up to its limit is kept, as for a settled one.
    let d = &r.diagnostics;
    assert!(
        d.peak_overlap_generation
            .is_some_and(|o| (0.0..0.3).contains(&o))
    );
    assert!(d.energy_error_generation.is_some_and(f64::is_finite));
}

#[test]
fn the_saved_sample_and_end_state_re_measure_to_the_runs_values_and_vtk_frames_exist() {
    let dir = temp_dir("state");
    let state = dir.join("end.json");
    let sample = dir.join("sample.json");
    let vtk = dir.join("vtk");
    std::fs::create_dir_all(&dir).unwrap();
    let job = small_job(DeviceKind::PlaneStrain, 1e4);
    let r = run_job(
        &job,
        &RunOptions {
            save_state: Some(state.clone()),
            save_sample: Some(sample.clone()),
            vtk: Some((vtk.clone(), 0.2)),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let snap = read_state(&state).unwrap();
    assert_eq!(snap.bodies.len(), r.remaining_particles);
    let m = measure_heap(&snap, &MeasureSettings::default(), StateKind::Final);
    assert_eq!(m.aor_deg, r.measurements.aor_deg);
    let settled = read_state(&sample).unwrap();
    let m0 = measure_heap(&settled, &r.job.measure, StateKind::Initial);
    assert_eq!(m0.void_ratio_initial, r.measurements.void_ratio_initial);
    assert_eq!(settled.bodies.len(), r.initial_particles);
    let mut names: Vec<String> = std::fs::read_dir(&vtk)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    // Start of each phase, every 0.2 s, and the end.
    assert!(names.len() >= 8, "{names:?}");
    assert!(names.contains(&"particles_00000.vtk".to_string()));
    let first = std::fs::read_to_string(vtk.join("particles_00000.vtk")).unwrap();
    assert!(first.starts_with("# vtk DataFile Version 3.0"));
    assert!(first.contains(&format!("POINTS {} double", 4 * 150)));
    assert!(first.contains("SCALARS body_id int 1"));
    let walls = std::fs::read_to_string(vtk.join("walls_00000.vtk")).unwrap();
    assert!(
        walls.contains("POLYGONS 6 "),
        "six walls of the plane-strain box"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default runs of each device (minutes each):
/// `cargo test --release --test scene_runs -- --ignored --nocapture`
#[test]
#[ignore]
fn default_plane_strain_run() {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.seed = 1;
    job.rho = 10_000.0;
    job.wall_speed_factor = WallSpeedFactor::Factor(1e4);
    let r = run(&job);
    println!("{}", serde_json::to_string(&r.physics()).unwrap());
    assert_heap(&r);
}

#[test]
#[ignore]
fn default_axisymmetric_run() {
    let mut job = Job::new(DeviceKind::Axisymmetric);
    job.seed = 1;
    job.rho = 10_000.0;
    job.wall_speed_factor = WallSpeedFactor::Factor(10.0);
    let r = run(&job);
    println!("{}", serde_json::to_string(&r.physics()).unwrap());
    assert_heap(&r);
}
