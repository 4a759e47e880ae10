//! The job: its key names, defaults, validation messages; the devices' lengths and losses.

use aor_campaign::run::{Job, WallSpeedFactor, generation_key};
use aor_campaign::scene::loss::is_lost;
use aor_campaign::scene::{DeviceGeometry, DeviceKind, Geometry};
use nalgebra::Vector3;

fn filled_error(json: &str) -> String {
    Job::from_json(json)
        .and_then(|j| j.filled().map(|_| ()))
        .expect_err("the job must be refused")
}

#[test]
fn a_minimal_job_is_filled_with_the_defaults_and_filling_again_changes_nothing() {
    let job = Job::from_json(r#"{"device": "plane-strain"}"#).unwrap();
    let (filled, warnings) = job.filled().unwrap();
    assert!(warnings.is_empty());
    assert_eq!(filled.n_part, Some(2150));
    assert_eq!(filled.dt_fraction, Some(0.3));
    assert_eq!(
        filled.phi_gen,
        Some(35.5),
        "phi_gen defaults to the phi_pp mean"
    );
    assert_eq!(filled.geometry.l_par, Some(0.10));
    assert_eq!(filled.geometry.w_par, Some(0.10));
    assert_eq!(filled.geometry.ridge_height, Some(0.005));
    assert_eq!(
        filled.geometry.r_cyl, None,
        "no lengths of the other device"
    );
    let text = serde_json::to_string(&filled).unwrap();
    for key in [
        "\"device\":\"plane-strain\"",
        "\"model\":\"clump\"",
        "\"n_part\":2150",
        "\"seed\":0",
        "\"rho\":1111",
        "\"wall_speed_factor\":1",
        "\"dt_fraction\":0.3",
        "\"phi_gen\":35.5",
        "\"contact\":{\"kn\":58250",
        "\"phi_pp\":{\"normal\"",
        "\"e_n_pw\":",
        "\"damping\":\"exact\"",
        "\"geometry\":",
        "\"stop\":",
        "\"measure\":",
    ] {
        assert!(text.contains(key), "{key} missing from {text}");
    }
    let again = Job::from_json(&text).unwrap().filled().unwrap().0;
    assert_eq!(again, filled);
}

#[test]
fn instant_and_numbers_are_both_wall_speed_factors() {
    let j =
        Job::from_json(r#"{"device": "axisymmetric", "wall_speed_factor": "instant"}"#).unwrap();
    assert_eq!(j.wall_speed_factor, WallSpeedFactor::Instant);
    let text = serde_json::to_string(&j).unwrap();
    assert!(text.contains("\"wall_speed_factor\":\"instant\""));
    let j = Job::from_json(r#"{"device": "axisymmetric", "wall_speed_factor": 10}"#).unwrap();
    assert_eq!(j.wall_speed_factor, WallSpeedFactor::Factor(10.0));
}

#[test]
fn validation_messages_name_the_field() {
    let cases = [
        (
            r#"{"device": "plane-strain", "wall_speed_factor": -3}"#,
            "wall_speed_factor must be positive or \"instant\", got -3",
        ),
        (
            r#"{"device": "plane-strain", "wall_speed_factor": "fast"}"#,
            "wall_speed_factor must be a number or \"instant\", got \"fast\"",
        ),
        (
            r#"{"device": "plane-strain", "rho": 0}"#,
            "rho must lie in [1, 1e6] kg/m^3, got 0.0",
        ),
        (
            r#"{"device": "plane-strain", "rho": 1e300}"#,
            "rho must lie in [1, 1e6] kg/m^3, got 1e300",
        ),
        (
            r#"{"device": "plane-strain", "n_part": 100000000000}"#,
            "n_part 100000000000 is above the largest sample this program runs, 1000000 grains",
        ),
        (
            r#"{"device": "plane-strain", "n_part": 0}"#,
            "n_part must be at least 1",
        ),
        (
            r#"{"device": "plane-strain", "dt": 1e-5, "dt_fraction": 0.3}"#,
            "give dt or dt_fraction, not both",
        ),
        (
            r#"{"device": "plane-strain", "dt_fraction": -1}"#,
            "dt_fraction must be positive",
        ),
        (
            r#"{"device": "plane-strain", "phi_gen": 95}"#,
            "phi_gen must lie in [0, 90)",
        ),
        (
            r#"{"device": "plane-strain", "contact": {"kn": -1}}"#,
            "contact.kn must lie in [1e-3, 1e12] N/m, got -1.0",
        ),
        (
            r#"{"device": "plane-strain", "contact": {"kn": 5.825e300}}"#,
            "contact.kn must lie in [1e-3, 1e12] N/m, got 5.825e300",
        ),
        (
            r#"{"device": "plane-strain", "dt": 1e-12}"#,
            "this job could need 2.442e13 steps (dt 1.000e-12 s;",
        ),
        (
            r#"{"device": "axisymmetric", "wall_speed_factor": 1e-9}"#,
            "s of wall travel",
        ),
        (
            r#"{"device": "plane-strain", "stop": {"repose_max_time_s": 1e12}}"#,
            "check dt, dt_fraction, rho, contact.kn, wall_speed_factor and stop.*_max_time_s",
        ),
        (
            r#"{"device": "plane-strain", "contact": {"e_n_pp": {"fixed": 1.5}}}"#,
            "contact.e_n_pp must give restitution in (0, 1]",
        ),
        (
            r#"{"device": "plane-strain", "contact": {"phi_pw": {"uniform": [30, 20]}}}"#,
            "contact.phi_pw: uniform needs lo <= hi",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"l_par": -0.1}}"#,
            "geometry.l_par must be a positive length",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"w_par": 1e6}}"#,
            "geometry.w_par is 1000000.0 m, above the 10 m this program runs",
        ),
        (
            r#"{"device": "axisymmetric", "geometry": {"rim_height": 0.2}}"#,
            "geometry.rim_height (0.2) must be below geometry.h_cyl",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"wall_travel": -1}}"#,
            "geometry.wall_travel must be a length >= 0",
        ),
        (
            r#"{"device": "plane-strain", "stop": {"repose_max_time_s": -1}}"#,
            "stop.repose_max_time_s must be a finite number >= 0",
        ),
        (
            r#"{"device": "plane-strain", "measure": {"subvolume_c": 0.3}}"#,
            "measure.subvolume_c must lie in (0.5, 1]",
        ),
        (
            r#"{"device": "plane-strain", "wall_speed": 3}"#,
            "unknown field `wall_speed`",
        ),
        (
            r#"{"device": "plane-strain", "stop": {"check": 3}}"#,
            "unknown field `check`",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"r_cyl": 0.05}}"#,
            "geometry.r_cyl is not a length of the plane-strain device",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"loss_margin": -0.01}}"#,
            "geometry.loss_margin must be a length >= 0, got -0.01",
        ),
        (
            r#"{"device": "plane-strain", "geometry": {"ridge_thickness": -1}}"#,
            "geometry.ridge_thickness must be a length >= 0",
        ),
        (
            r#"{"device": "axisymmetric", "geometry": {"side_wall_extension": 0.01}}"#,
            "geometry.side_wall_extension is not a length of the axisymmetric device",
        ),
        (
            r#"{"device": "plane-strain", "sleep": {"speed_ratio": 0}}"#,
            "sleep.speed_ratio must be a positive number",
        ),
        (
            r#"{"device": "plane-strain", "model": "potential", "sleep": {"enabled": true}}"#,
            "sleep.enabled is implemented for model \"clump\" only",
        ),
        (r#"{"device": "sideways"}"#, "unknown variant `sideways`"),
        (r#"{"seed": 1}"#, "missing field `device`"),
    ];
    for (json, expected) in cases {
        let e = filled_error(json);
        assert!(
            e.contains(expected),
            "{json}: got {e:?}, expected {expected:?}"
        );
    }
}

#[test]
fn a_fast_axisymmetric_wall_is_warned_about_not_refused() {
    let job = Job::from_json(r#"{"device": "axisymmetric", "wall_speed_factor": 100}"#).unwrap();
    let (_, warnings) = job.filled().unwrap();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].contains("above 10"), "{warnings:?}");
    let plane = Job::from_json(r#"{"device": "plane-strain", "wall_speed_factor": 1e4}"#).unwrap();
    assert!(plane.filled().unwrap().1.is_empty());
}

#[test]
fn container_lengths_scale_with_the_cube_root_of_n_part_but_not_ridge_or_rim() {
    let g = DeviceGeometry::resolve(DeviceKind::PlaneStrain, 2150 * 8, &Geometry::default());
    let DeviceGeometry::PlaneStrain {
        l_par,
        w_par,
        h_par,
        ridge_height,
        ..
    } = g
    else {
        panic!()
    };
    assert!((l_par - 0.2).abs() < 1e-12 && (w_par - 0.2).abs() < 1e-12);
    assert!((h_par - 0.38).abs() < 1e-12);
    assert_eq!(ridge_height, 0.005);
    let g = DeviceGeometry::resolve(DeviceKind::Axisymmetric, 308, &Geometry::default());
    let DeviceGeometry::Axisymmetric {
        r_cyl, rim_height, ..
    } = g
    else {
        panic!()
    };
    assert!((r_cyl - 0.08 * (308.0f64 / 2468.0).cbrt()).abs() < 1e-12);
    assert_eq!(rim_height, 0.01);
    // An override is an absolute length, not scaled.
    let o = Geometry {
        r_cyl: Some(0.05),
        ..Geometry::default()
    };
    let DeviceGeometry::Axisymmetric { r_cyl, .. } =
        DeviceGeometry::resolve(DeviceKind::Axisymmetric, 100, &o)
    else {
        panic!()
    };
    assert_eq!(r_cyl, 0.05);
}

#[test]
fn grains_are_lost_past_the_ridge_or_rim_or_below_the_floor() {
    let r = 5e-3;
    let ps = DeviceGeometry::resolve(DeviceKind::PlaneStrain, 2150, &Geometry::default());
    assert!(!is_lost(&ps, &Vector3::new(0.1 + 0.9 * r, 0.05, 0.0), r));
    assert!(is_lost(&ps, &Vector3::new(0.1 + 1.1 * r, 0.05, 0.02), r));
    assert!(is_lost(&ps, &Vector3::new(0.05, 0.05, -1.1 * r), r));
    let ax = DeviceGeometry::resolve(DeviceKind::Axisymmetric, 2468, &Geometry::default());
    let out = (0.08 + 1.1 * r) / 2f64.sqrt();
    assert!(is_lost(&ax, &Vector3::new(out, out, 0.01), r));
    let inside = (0.08 + 0.9 * r) / 2f64.sqrt();
    assert!(!is_lost(&ax, &Vector3::new(inside, inside, 0.01), r));
    // YADE's loss line, 1 cm past the ridge.
    let yade = DeviceGeometry::resolve(
        DeviceKind::PlaneStrain,
        2150,
        &Geometry {
            loss_margin: Some(0.01),
            ..Geometry::default()
        },
    );
    assert!(!is_lost(&yade, &Vector3::new(0.1 + 1.9 * r, 0.05, 0.02), r));
    assert!(is_lost(&yade, &Vector3::new(0.1 + 2.1 * r, 0.05, 0.02), r));
}

#[test]
fn default_valued_switches_leave_the_job_and_its_key_unchanged() {
    // `sleep`, `measure.tetrahedra`, `stop.generation_damping_in_flight` and the
    // YADE-matching lengths are left out of a job's
    // JSON while they hold their defaults: the jobs of existing campaigns keep their keys.
    let (job, _) = Job::from_json(r#"{"device": "plane-strain"}"#)
        .unwrap()
        .filled()
        .unwrap();
    let text = serde_json::to_string(&job).unwrap();
    for key in [
        "sleep",
        "tetrahedra",
        "loss_margin",
        "side_wall_extension",
        "ridge_thickness",
        "generation_damping_in_flight",
        "phi_gen_wall",
        "stability",
    ] {
        assert!(!text.contains(key), "{key} in {text}");
    }
    // A set phi_gen_wall is part of the sample's key; a bad one names the field.
    let (dt, _) = job.time_step();
    let (walled, _) = Job::from_json(r#"{"device": "plane-strain", "phi_gen_wall": 27.2}"#)
        .unwrap()
        .filled()
        .unwrap();
    assert_ne!(generation_key(&job, dt), generation_key(&walled, dt));
    assert!(generation_key(&walled, dt).contains("\"phi_gen_wall\":27.2"));
    let err = Job::from_json(r#"{"device": "plane-strain", "phi_gen_wall": 95}"#)
        .unwrap()
        .filled()
        .unwrap_err();
    assert!(err.contains("phi_gen_wall"), "{err}");
    // So is a stability check set apart from its default.
    let (relaxed, _) = Job::from_json(
        r#"{"device": "plane-strain", "stability": {"energy_growth_tolerance": null}}"#,
    )
    .unwrap()
    .filled()
    .unwrap();
    assert!(relaxed.stability.energy_growth_tolerance.is_none());
    assert_ne!(generation_key(&job, dt), generation_key(&relaxed, dt));
    for (bad, field) in [
        (r#"{"max_overlap_fraction": 0}"#, "max_overlap_fraction"),
        (
            r#"{"energy_growth_tolerance": -1}"#,
            "energy_growth_tolerance",
        ),
    ] {
        let text = format!(r#"{{"device": "plane-strain", "stability": {bad}}}"#);
        let err = Job::from_json(&text).unwrap().filled().unwrap_err();
        assert!(err.contains(field), "{err}");
    }
    let (off, _) = Job::from_json(
        r#"{"device": "plane-strain", "stop": {"generation_damping_in_flight": false}}"#,
    )
    .unwrap()
    .filled()
    .unwrap();
    assert!(
        serde_json::to_string(&off)
            .unwrap()
            .contains("\"generation_damping_in_flight\":false")
    );
    let (on, _) = Job::from_json(r#"{"device": "plane-strain", "sleep": {"enabled": true}}"#)
        .unwrap()
        .filled()
        .unwrap();
    assert!(serde_json::to_string(&on).unwrap().contains("\"sleep\""));
}

/// `potential_solver`: out of the job's JSON (and key) at its default `"newton"`, in it as
/// `"interior-point"`, refused by name on a clump job or with an unknown solver; the
/// sample cache key of a potential-particle job names the solver even at its default.
#[test]
fn the_potential_solver_is_a_potential_particle_job_field() {
    let newton = Job::from_json(r#"{"device": "plane-strain", "model": "potential"}"#)
        .unwrap()
        .filled()
        .unwrap()
        .0;
    let json = serde_json::to_value(&newton).unwrap();
    assert!(json.get("potential_solver").is_none(), "{json}");
    let ip = Job::from_json(
        r#"{"device": "plane-strain", "model": "potential", "potential_solver": "interior-point"}"#,
    )
    .unwrap()
    .filled()
    .unwrap()
    .0;
    assert_eq!(
        serde_json::to_value(&ip).unwrap()["potential_solver"],
        "interior-point"
    );
    let (kn, ki) = (generation_key(&newton, 1e-5), generation_key(&ip, 1e-5));
    assert!(kn.contains(r#""potential_solver":"newton""#), "{kn}");
    assert!(
        ki.contains(r#""potential_solver":"interior-point""#),
        "{ki}"
    );
    let clump = Job::from_json(r#"{"device": "plane-strain"}"#)
        .unwrap()
        .filled()
        .unwrap()
        .0;
    assert!(!generation_key(&clump, 1e-5).contains("potential_solver"));
    let e = filled_error(r#"{"device": "plane-strain", "potential_solver": "interior-point"}"#);
    assert!(
        e.contains("potential_solver") && e.contains("\"potential\" only"),
        "{e}"
    );
    let e = Job::from_json(
        r#"{"device": "plane-strain", "model": "potential", "potential_solver": "simplex"}"#,
    )
    .unwrap_err();
    assert!(
        e.contains("potential_solver") || e.contains("simplex"),
        "{e}"
    );
}
