//! The contact laws as a job asks for them (docs/physics.md#hertz-mindlin): Hertz–Mindlin's
//! fields, their refusals by name, the same drawn friction and restitution under either
//! law, the reference time of a Hertz job, and a small Hertz run of both devices. The
//! impacts against Chung & Ooi's benchmark tests are `verify` cases (tests/verify.rs).

use aor_campaign::dem::contact::hertz::{Elastic, Hertz, damping_for_restitution};
use aor_campaign::dem::contact::material::pair_identity;
use aor_campaign::dem::{ContactModel, DampingRecipe, Distribution};
use aor_campaign::run::{Job, RunOptions, run_job};
use aor_campaign::scene::{DeviceKind, RunStatus};

/// A small Hertz job of spheres: a soft material (5 MPa, as calibrations of soft grains
/// use), friction 20 degrees, restitution 0.5.
const HERTZ_JOB: &str = r#"{"device": "plane-strain", "grain": "sphere", "n_part": 150,
  "seed": 1, "rho": 10000, "wall_speed_factor": 1000,
  "contact": {"model": "hertz-mindlin",
    "grain_material": {"youngs_modulus": 5e6, "poisson_ratio": 0.3},
    "phi_pp": {"fixed": 20}, "phi_pw": {"fixed": 20},
    "e_n_pp": {"fixed": 0.5}, "e_n_pw": {"fixed": 0.5}}}"#;

fn refused(json: &str) -> String {
    Job::from_json(json)
        .and_then(|j| j.filled().map(|_| ()))
        .expect_err("the job must be refused")
}

/// `HERTZ_JOB` with its contact block's `field` set to `value`.
fn with_contact(field: &str, value: serde_json::Value) -> String {
    let mut v: serde_json::Value = serde_json::from_str(HERTZ_JOB).unwrap();
    v["contact"][field] = value;
    v.to_string()
}

#[test]
fn bad_hertz_parameters_are_refused_by_name() {
    let material = |e: f64, nu: f64| serde_json::json!({"youngs_modulus": e, "poisson_ratio": nu});
    for (field, value, says) in [
        (
            "grain_material",
            material(5e6, 0.5),
            "contact.grain_material.poisson_ratio",
        ),
        (
            "grain_material",
            material(5e6, -1.0),
            "contact.grain_material.poisson_ratio",
        ),
        (
            "grain_material",
            material(0.0, 0.3),
            "contact.grain_material.youngs_modulus",
        ),
        (
            "grain_material",
            material(-5e6, 0.3),
            "contact.grain_material.youngs_modulus",
        ),
        (
            "wall_material",
            material(5e6, 0.7),
            "contact.wall_material.poisson_ratio",
        ),
        (
            "grain_material",
            serde_json::Value::Null,
            "needs contact.grain_material",
        ),
        (
            "kn",
            serde_json::json!(1e5),
            "contact.kn is the linear law's",
        ),
        (
            "ks_over_kn",
            serde_json::json!(0.5),
            "contact.ks_over_kn is the linear law's",
        ),
    ] {
        let err = refused(&with_contact(field, value));
        assert!(err.contains(says), "{field}: {err}");
    }
    // A material on a linear job is read by nothing: refused.
    let err = refused(&with_contact("model", serde_json::json!("linear")));
    assert!(err.contains("contact.grain_material is read by"), "{err}");
    // An unknown law is named.
    let err = refused(&with_contact("model", serde_json::json!("hooke")));
    assert!(err.contains("hooke"), "{err}");
    // Potential particles have no contact radius for Hertz's springs.
    let mut v: serde_json::Value = serde_json::from_str(HERTZ_JOB).unwrap();
    v["model"] = serde_json::json!("potential");
    v.as_object_mut().unwrap().remove("grain");
    let err = refused(&v.to_string());
    assert!(err.contains("not defined for model \"potential\""), "{err}");
}

/// A linear job's JSON names none of the new fields (its key is unchanged: the campaign
/// files' keys are pinned in tests/campaign_keys.rs); a Hertz job names its law and
/// materials, and the defaults shown to reports name the law of either.
#[test]
fn the_law_stays_out_of_a_linear_jobs_json() {
    let linear = Job::from_json(r#"{"device": "plane-strain"}"#).unwrap();
    let text = serde_json::to_string(&linear.filled().unwrap().0).unwrap();
    for absent in ["\"model\":\"linear\"", "grain_material", "wall_material"] {
        assert!(!text.contains(absent), "{absent} in {text}");
    }
    let shown = aor_campaign::run::job::with_defaults_shown(serde_json::from_str(&text).unwrap());
    assert_eq!(shown["contact"]["model"], "linear");
    let hertz = Job::from_json(HERTZ_JOB).unwrap().filled().unwrap().0;
    let text = serde_json::to_string(&hertz).unwrap();
    assert!(text.contains("\"model\":\"hertz-mindlin\""), "{text}");
    assert!(text.contains("\"youngs_modulus\":5000000.0"), "{text}");
}

/// The same seed and contact draw the same friction and restitution under either law: the
/// friction coefficient is the same number, and each law's damping is its recipe's for that
/// restitution.
#[test]
fn either_law_draws_the_same_friction_and_restitution() {
    let mut linear = ContactModel::study_default();
    linear.particle_particle.restitution = Distribution::normal(0.6, 0.1, 2.0);
    let material = Elastic {
        youngs_modulus: 5e6,
        poisson_ratio: 0.3,
    };
    let hertz_law = Hertz::new(&material, &material);
    let mut hertz = linear.clone();
    hertz.hertz = Some(hertz_law);
    let m_eff = 1.5e-3;
    for k in 0..200u64 {
        let identity = pair_identity(k, 7 * k + 3);
        for wall in [false, true] {
            let (dl, dh) = (
                linear.drawn(11, identity, wall),
                hertz.drawn(11, identity, wall),
            );
            assert_eq!(dl, dh);
            let (pl, ph) = (
                linear.draw(11, identity, wall, m_eff),
                hertz.draw(11, identity, wall, m_eff),
            );
            assert_eq!(pl.mu, ph.mu);
            let b = aor_campaign::dem::damping_for_restitution(dl.restitution, linear.damping);
            assert_eq!(pl.cn, 2.0 * b * (linear.kn * m_eff).sqrt());
            let e_star = if wall {
                hertz_law.wall.e_star
            } else {
                hertz_law.pair.e_star
            };
            let eta = damping_for_restitution(dl.restitution, DampingRecipe::Exact);
            assert_eq!(ph.cn, eta * (4.0 / 3.0 * e_star * m_eff).sqrt());
        }
    }
}

/// A Hertz job's step is `dt_fraction` of its reference time, the shortest Hertz impact at
/// the scene's free-fall speed over pi; the result gives both and the Rayleigh time.
#[test]
fn a_hertz_jobs_step_follows_its_shortest_impact() {
    let job = Job::from_json(HERTZ_JOB).unwrap().filled().unwrap().0;
    let (dt, t_ref) = job.time_step();
    assert_eq!(dt, 0.3 * t_ref);
    let model = job.contact.model();
    let h = model.hertz.unwrap();
    let mix = job.mix();
    let m = job.rho * mix.lightest_volume();
    let r = job.smallest_contact_radius();
    let v = aor_campaign::scene::free_fall_speed(&mix, &job.device_geometry(), job.n_part());
    assert_eq!(t_ref, h.shortest_contact(m, r, v) / std::f64::consts::PI);
    // The wall is the grains' own material by default, the same E* as a pair: the grain on a
    // grain (half the reduced mass, half the radius) is the shorter impact, by 2^{-1/5}.
    let wall = 2.8683 * (m * m / (r * h.wall.e_star.powi(2) * v)).powf(0.2);
    let shortest = h.shortest_contact(m, r, v);
    assert!(
        (shortest / wall - 0.5f64.powf(0.2)).abs() < 1e-12,
        "{shortest} {wall}"
    );
}

/// A small Hertz run of each device settles, and its result names its reference times.
#[test]
fn a_small_hertz_run_of_each_device_settles() {
    for device in [DeviceKind::PlaneStrain, DeviceKind::Axisymmetric] {
        let mut job = Job::from_json(HERTZ_JOB).unwrap();
        job.device = device;
        if device == DeviceKind::Axisymmetric {
            job.wall_speed_factor = aor_campaign::run::WallSpeedFactor::Factor(10.0);
        }
        let r = run_job(&job, &RunOptions::default()).expect("the job runs");
        assert_eq!(
            r.status,
            RunStatus::Settled,
            "{device:?}: {:?}",
            r.diagnostics
        );
        assert!(r.measurements.aor_deg.is_some(), "{device:?}: no angle");
        assert!(r.t_rayleigh_s.unwrap() > r.t_ref_s, "{device:?}");
        let peak = r.diagnostics.peak_overlap_generation.unwrap();
        assert!(
            peak < r.diagnostics.overlap_limit.unwrap(),
            "{device:?}: {peak}"
        );
    }
}

/// A campaign that varies the law names the bad value and what the path takes.
#[test]
fn a_campaign_varying_the_law_names_a_bad_value() {
    let campaign = |values: &str| {
        format!(
            r#"{{"name": "laws", "base": {{"device": "plane-strain", "grain": "sphere"}},
              "vary": [{{"params": ["contact.model", "contact.grain_material"], "values": {values}}}],
              "seeds": 1}}"#
        )
    };
    let expand =
        |values: &str| aor_campaign::campaign::expand::expand("laws.json", &campaign(values));
    let good =
        r#"[["linear", null], ["hertz-mindlin", {"youngs_modulus": 5e7, "poisson_ratio": 0.35}]]"#;
    assert_eq!(expand(good).unwrap().jobs.len(), 2);
    let err = expand(r#"[["hooke", null]]"#).unwrap_err().to_string();
    assert!(
        err.contains("contact.model") && err.contains("hooke"),
        "{err}"
    );
    let err = expand(r#"[["hertz-mindlin", {"youngs_modulus": 5e7, "poisson_ratio": 0.6}]]"#)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("contact.grain_material.poisson_ratio"),
        "{err}"
    );
}
