//! Smaller checks of the kernel's pieces: damping recipes, distributions, walls, removal.

use aor_campaign::dem::*;
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;

#[test]
fn exact_recipe_inverts_the_restitution_formula() {
    // Newton iterations to 1e-15: the round trip must agree to 1e-9.
    for e in [0.05, 0.3, 0.5, 0.8, 0.95, 0.999] {
        let b = damping_for_restitution(e, DampingRecipe::Exact);
        assert!(
            (restitution_of_damping(b) - e).abs() < 1e-9,
            "e {e} -> b {b}"
        );
    }
    // The three branches of the formula join continuously at b = 1/sqrt(2) and b = 1.
    for b0 in [std::f64::consts::FRAC_1_SQRT_2, 1.0] {
        let (lo, hi) = (
            restitution_of_damping(b0 - 1e-9),
            restitution_of_damping(b0 + 1e-9),
        );
        assert!((lo - hi).abs() < 1e-6, "jump at {b0}: {lo} vs {hi}");
    }
}

#[test]
fn ratio_recipe_matches_the_study_value() {
    // docs/physics.md#damping-recipes: beta_n ≈ 0.071 for e_n = 0.8.
    let b = damping_for_restitution(0.8, DampingRecipe::Ratio);
    assert!((b - 0.0709).abs() < 5e-4, "{b}");
}

#[test]
fn distributions_draw_within_their_support_and_reject_bad_parameters() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let d = Distribution::normal(35.5, 2.0, 2.0);
    let draws: Vec<f64> = (0..20_000).map(|_| d.sample(&mut rng)).collect();
    assert!(draws.iter().all(|v| (31.5..=39.5).contains(v)));
    let mean = draws.iter().sum::<f64>() / draws.len() as f64;
    // Standard error of the mean 2/sqrt(20000) = 0.014: 0.1 is seven of them.
    assert!((mean - 35.5).abs() < 0.1, "{mean}");
    assert!(
        Distribution::Uniform([2.0, 1.0])
            .validate()
            .unwrap_err()
            .contains("lo <= hi")
    );
    assert!(Distribution::Empirical(vec![]).validate().is_err());
    assert!(
        Distribution::normal(1.0, -1.0, 2.0)
            .validate()
            .unwrap_err()
            .contains("std")
    );
    let json: Distribution =
        serde_json::from_str(r#"{"normal": {"mean": 0.8, "std": 0.05}}"#).unwrap();
    assert_eq!(json, Distribution::normal(0.8, 0.05, 2.0));
    assert!(serde_json::from_str::<Distribution>(r#"{"gauss": 1}"#).is_err());
}

#[test]
fn contact_draws_depend_only_on_seed_and_identity() {
    let model = ContactModel::study_default();
    let a = model.draw(5, 1234, false, 1e-3);
    assert_eq!(a, model.draw(5, 1234, false, 1e-3));
    assert_ne!(a, model.draw(6, 1234, false, 1e-3));
    assert_ne!(a, model.draw(5, 1235, false, 1e-3));
    let mut generation = model.clone();
    generation.friction_override_deg = Some(10.0);
    assert!((generation.draw(5, 1234, false, 1e-3).mu - 10f64.to_radians().tan()).abs() < 1e-12);
    // Walls follow the same override unless they have their own (phi_gen_wall).
    let tan = |deg: f64| deg.to_radians().tan();
    assert!((generation.draw(5, 1234, true, 1e-3).mu - tan(10.0)).abs() < 1e-12);
    generation.wall_friction_override_deg = Some(20.0);
    assert!((generation.draw(5, 1234, true, 1e-3).mu - tan(20.0)).abs() < 1e-12);
    assert!((generation.draw(5, 1234, false, 1e-3).mu - tan(10.0)).abs() < 1e-12);
}

#[test]
fn walls_are_one_sided_and_edges_touch_from_every_side() {
    let r = 1e-3;
    let floor = Wall::new(
        "floor",
        WallShape::Plane {
            normal: Vector3::z(),
        },
        Vector3::zeros(),
    );
    assert!(floor.touch(&Vector3::new(0.0, 0.0, 0.5e-3), r).is_some());
    assert!(
        floor.touch(&Vector3::new(0.0, 0.0, -0.5e-3), r).is_none(),
        "behind the face"
    );
    // A ridge plate in x = 0 facing -x, z in [0, 5 mm], with a live top edge.
    let ridge = Wall::new(
        "ridge",
        WallShape::Rect {
            normal: -Vector3::x(),
            u: Vector3::z(),
            half_u: 2.5e-3,
            half_v: 0.05,
            edges: [false, true, false, false],
        },
        Vector3::new(0.0, 0.05, 2.5e-3),
    );
    let over_edge = ridge
        .touch(&Vector3::new(0.3e-3, 0.05, 5.5e-3), r)
        .expect("edge contact");
    assert!(
        over_edge.normal.z > 0.0 && over_edge.normal.x > 0.0,
        "pushed up and outward"
    );
    assert!((over_edge.overlap - (r - (0.3e-3f64.hypot(0.5e-3)))).abs() < 1e-12);
    // Cylinder: inner face, one-sided, and its top edge.
    let tube = Wall::new(
        "tube",
        WallShape::Cylinder {
            radius: 0.08,
            height: 0.09,
            top_edge: true,
        },
        Vector3::zeros(),
    );
    let inside = tube
        .touch(&Vector3::new(0.0795, 0.0, 0.05), r)
        .expect("inner face");
    assert!((inside.normal + Vector3::x()).norm() < 1e-12);
    assert!(
        tube.touch(&Vector3::new(0.0805, 0.0, 0.05), r).is_none(),
        "outside the tube"
    );
    assert!(
        tube.touch(&Vector3::new(0.0805, 0.0, 0.0905), r).is_some(),
        "rolling over the rim"
    );
}

#[test]
fn removing_bodies_keeps_the_energy_books_and_the_others_moving() {
    let mut w = World::new(
        Params {
            dt: 1e-5,
            contact: ContactModel::fixed(58_250.0, 0.37, 30.0, 30.0, 0.5),
            ..Params::default()
        },
        vec![ClumpTemplate::jgs_tetra()],
    );
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            normal: Vector3::z(),
        },
        Vector3::zeros(),
    ));
    for k in 0..3 {
        w.add_body(
            0,
            1111.0,
            Vector3::new(0.02 * k as f64, 0.0, 0.006),
            UnitQuaternion::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    w.run(2000).unwrap();
    let before = w.energy();
    let removed = w.remove_bodies(&[false, true, false]);
    assert_eq!(removed.len(), 1);
    assert_eq!(removed[0].uid, 1);
    assert_eq!(w.bodies().uid, vec![0, 2]);
    let after = w.energy();
    assert!((after.total - before.total).abs() < 1e-12 * before.total.abs().max(1e-12));
    w.run(100).unwrap();
    assert_eq!(w.spheres().len(), 8);
}

#[test]
fn a_moving_wall_enters_the_contact_and_its_work_is_booked() {
    // An elastic, frictionless sphere hit by a wall moving at V leaves at 2V (the wall's mass
    // is infinite); the kinetic energy it gains is the wall's work. dt = t_ref/100: the
    // collision is resolved to well under 1 %.
    let sphere = ClumpTemplate::sphere(5e-3).unwrap();
    let m = 10_000.0 * sphere.volume;
    let dt = 0.01 * (m / 58_250.0f64).sqrt();
    let mut w = World::new(
        Params {
            dt,
            gravity: Vector3::zeros(),
            contact: ContactModel::fixed(58_250.0, 0.37, 0.0, 0.0, 1.0),
            ..Params::default()
        },
        vec![sphere],
    );
    let wall = w.add_wall(Wall::new(
        "piston",
        WallShape::Plane {
            normal: Vector3::x(),
        },
        Vector3::zeros(),
    ));
    w.walls_mut()[wall].velocity = Vector3::new(0.1, 0.0, 0.0);
    w.add_body(
        0,
        10_000.0,
        Vector3::new(5.1e-3, 0.0, 0.0),
        UnitQuaternion::identity(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    w.run(3000).unwrap();
    let v = w.bodies().velocity[0].x;
    assert!((v - 0.2).abs() < 2e-3, "sphere leaves at {v}");
    let e = w.energy();
    assert!(
        (e.wall_work - 0.5 * m * v * v).abs() < 1e-2 * e.wall_work,
        "{e:?}"
    );
    assert!(e.error.abs() < 1e-2 * e.wall_work, "{e:?}");
}

#[test]
fn local_damping_slows_free_fall_only_when_it_acts_in_flight() {
    // A grain falling from rest for 0.1 s, touching nothing: Cundall's damping opposes the
    // net force |m g| along the velocity, so the fall accelerates at (1 - lambda) g; with
    // `damp_in_flight` off it is a free fall at g. The leapfrog integrates a constant force
    // exactly up to rounding, so the speeds agree to 1e-9 relative.
    let (lambda, steps, dt) = (0.3, 10_000, 1e-5);
    let fall = |damp_in_flight: bool| {
        let mut w = World::new(
            Params {
                dt,
                local_damping: lambda,
                damp_in_flight,
                ..Params::default()
            },
            vec![ClumpTemplate::jgs_tetra()],
        );
        w.add_body(
            0,
            1111.0,
            Vector3::new(0.0, 0.0, 1.0),
            UnitQuaternion::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        w.run(steps).unwrap();
        -w.bodies().velocity[0].z
    };
    let t = steps as f64 * dt;
    for (in_flight, g_eff) in [(true, (1.0 - lambda) * 9.81), (false, 9.81)] {
        let v = fall(in_flight);
        assert!(
            (v - g_eff * t).abs() < 1e-9 * g_eff * t,
            "damp_in_flight {in_flight}: fell at {v} m/s after {t} s, expected {}",
            g_eff * t
        );
    }
}
