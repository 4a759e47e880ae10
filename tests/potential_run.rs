//! `"model": "potential"` end to end: a small plane-strain job of potential particles
//! settles, forms a heap and is measured like a clump run.

use aor_campaign::run::{Job, Model, RunOptions, run_job};
use aor_campaign::scene::{DeviceKind, RunStatus};

#[test]
fn a_small_plane_strain_potential_run_settles_and_is_measured() {
    let text = r#"{"device":"plane-strain","model":"potential","n_part":40,"seed":3,"rho":1111,
        "wall_speed_factor":1000,
        "contact":{"kn":1200,"ks_over_kn":0.2,"phi_pp":{"fixed":35.5},"phi_pw":{"fixed":27.2},
                   "e_n_pp":{"fixed":0.8},"e_n_pw":{"fixed":0.8},"damping":"ratio"}}"#;
    let job = Job::from_json(text).expect("valid job");
    assert_eq!(job.model, Model::Potential);
    assert_eq!(job.device, DeviceKind::PlaneStrain);
    let r = run_job(&job, &RunOptions::default()).expect("runs");
    assert_eq!(r.status, RunStatus::Settled, "{:?}", r.diagnostics);
    assert_eq!(
        r.initial_particles,
        r.lost_particles + r.remaining_particles
    );
    assert!(r.lost_particles > 0, "no grain left the box");
    let aor = r.measurements.aor_deg.expect("an angle of repose");
    // A heap of 40 grains is a few grains high: any physical angle, not a value check.
    assert!(aor > 5.0 && aor < 70.0, "AOR {aor}");
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("potential-particle contact detection")
                && n.contains("0 unresolved")),
        "{:?}",
        r.notes
    );
}
