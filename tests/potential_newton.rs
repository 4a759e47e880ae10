//! The Newton solver of potential-particle contacts against the interior-point method on
//! random poses of the study's grain: a particle placed in the world evaluates as the posed
//! one, its exact chord end agrees with the bracketed root, and Newton's method from a warm
//! start near the optimum (the contact of the step before) lands on the interior-point
//! method's optimum within that method's own tolerance.

use aor_campaign::dem::potential::contact::exit_distance;
use aor_campaign::dem::potential::minimax::Potential;
use aor_campaign::dem::potential::newton::minimise_max_newton;
use aor_campaign::dem::potential::placed::Placed;
use aor_campaign::dem::potential::{
    Posed, PotentialShape, Solver, Start, detect, minimise_max, minimise_max_by,
};
use aor_campaign::verify::pp_poses::random_rotation;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// Two grains `d` apart along a random direction, each turned at random.
fn pair<'a>(s: &'a PotentialShape, rng: &mut ChaCha8Rng, d: f64) -> (Posed<'a>, Posed<'a>) {
    let a = Posed {
        shape: s,
        center: Vector3::new(1e-3, -2e-3, 5e-3),
        orientation: random_rotation(rng),
    };
    let b = Posed {
        shape: s,
        center: a.center + unit(rng) * d,
        orientation: random_rotation(rng),
    };
    (a, b)
}

/// Value, gradient and Hessian agree to rounding (1e-12 of their scale: f is of order one,
/// its gradient of order 1/R, its Hessian 1/R^2).
#[test]
fn a_placed_particle_evaluates_as_the_posed_one() {
    let s = PotentialShape::jgs_tetra_pp();
    let big_r = s.big_r;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let (p, _) = pair(&s, &mut rng, 0.0);
        let placed = Placed::of(&p).expect("four faces");
        let x = p.center + unit(&mut rng) * (rng.random_range(0.0..1.5) * big_r);
        let (e, g) = (p.eval(&x), placed.eval(&x));
        assert!((e.f - g.f).abs() < 1e-12, "f {} against {}", e.f, g.f);
        assert!((e.grad - g.grad).norm() < 1e-12 / big_r, "gradient");
        assert!(
            (e.hess - g.hess).norm() < 1e-12 / (big_r * big_r),
            "Hessian"
        );
        assert!((placed.value(&x) - g.f).abs() < 1e-12, "value");
    }
}

/// The exact end of a chord against the bracketed root (converged to 1e-14 relative), from
/// points inside the grain, along random directions: within 1e-12 R.
#[test]
fn the_exact_chord_end_agrees_with_the_bracketed_root() {
    let s = PotentialShape::jgs_tetra_pp();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut checked = 0;
    while checked < 5000 {
        let (p, _) = pair(&s, &mut rng, 0.0);
        let x = p.center + unit(&mut rng) * (rng.random_range(0.0..1.0) * s.big_r);
        if p.value(&x) >= 0.0 {
            continue;
        }
        let dir = unit(&mut rng);
        let exact = Placed::of(&p).unwrap().ray_exit(&x, &dir);
        let root = exit_distance(&p, &x, &dir, 4.0 * s.big_r);
        assert!(
            (exact - root).abs() < 1e-12 * s.big_r,
            "exact {exact}, root {root}"
        );
        checked += 1;
    }
}

/// From the interior-point optimum moved by up to 1e-3 R (more than a grain moves against
/// its neighbour in a step) and its multiplier by up to 0.02, Newton's method converges on
/// every pose, to a point within 2e-6 R of the interior-point one (whose own tolerance, a
/// duality gap of 1e-12, leaves about 1e-6 R) and a value within 1e-10 of it (Newton stops
/// at `|f_A - f_B| <= 1e-10`, so `max(f_A, f_B)` is within that of the optimum).
#[test]
fn newton_from_a_near_start_finds_the_interior_point_optimum() {
    let s = PotentialShape::jgs_tetra_pp();
    let scale = s.big_r;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for i in 0..3000 {
        // Overlapping, touching and apart (bounding spheres overlapping).
        let d = 2.0 * s.big_r * rng.random_range(0.5..1.05);
        let (a, b) = pair(&s, &mut rng, d);
        let (pa, pb) = (Placed::of(&a).unwrap(), Placed::of(&b).unwrap());
        let cold = Start {
            point: a.center + (b.center - a.center) * 0.5,
            lambda_a: None,
        };
        let reference = minimise_max(&a, &b, cold, scale).expect("the interior-point solve");
        let start = Start {
            point: reference.point + unit(&mut rng) * (rng.random_range(0.0..1e-3) * scale),
            lambda_a: Some((reference.lambda_a + rng.random_range(-0.02..0.02)).clamp(0.01, 0.99)),
        };
        let m = minimise_max_newton(&pa, &pb, start, scale)
            .unwrap_or_else(|e| panic!("pose {i}: Newton did not converge: {e:?}"));
        assert!(
            (m.point - reference.point).norm() < 2e-6 * scale,
            "pose {i}: {:e} R from the interior-point point",
            (m.point - reference.point).norm() / scale
        );
        assert!(
            (m.value - reference.value).abs() <= 1e-10,
            "pose {i}: {} against {}",
            m.value,
            reference.value
        );
        assert!(m.iterations <= 4, "pose {i}: {} iterations", m.iterations);
    }
}

/// A warm start far from the optimum (the other grain's centre, a wrong multiplier): where
/// Newton's method fails, the interior-point method takes over from the same start, so the
/// answer is the optimum either way.
#[test]
fn a_far_warm_start_still_finds_the_optimum() {
    let s = PotentialShape::jgs_tetra_pp();
    let scale = s.big_r;
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for i in 0..500 {
        let d = 2.0 * s.big_r * rng.random_range(0.6..1.0);
        let (a, b) = pair(&s, &mut rng, d);
        let cold = Start {
            point: a.center + (b.center - a.center) * 0.5,
            lambda_a: None,
        };
        let reference = minimise_max(&a, &b, cold, scale).unwrap();
        let far = Start {
            point: b.center,
            lambda_a: Some(0.9),
        };
        let m = minimise_max_by(Solver::Newton, &a, &b, far, scale)
            .unwrap_or_else(|e| panic!("pose {i}: {e:?}"));
        assert!(
            (m.point - reference.point).norm() < 4e-6 * scale,
            "pose {i}: {:e} R off",
            (m.point - reference.point).norm() / scale
        );
    }
}

/// The contact the pass sees: overlap, normal and point from a warm Newton detection
/// against a cold interior-point one, over overlapping poses.
#[test]
fn newton_detection_gives_the_interior_point_contact() {
    let s = PotentialShape::jgs_tetra_pp();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut touching = 0;
    for i in 0..2000 {
        let d = 2.0 * s.big_r * rng.random_range(0.5..0.95);
        let (a, b) = pair(&s, &mut rng, d);
        let cold = Start {
            point: a.center + (b.center - a.center) * 0.5,
            lambda_a: None,
        };
        let old = detect(&a, &b, cold, Solver::InteriorPoint).unwrap();
        let warm = Start {
            point: old.minimax.point + unit(&mut rng) * (1e-4 * s.big_r),
            lambda_a: Some(old.minimax.lambda_a),
        };
        let new = detect(&a, &b, warm, Solver::Newton).unwrap();
        match (old.touch, new.touch) {
            (Some(o), Some(n)) => {
                touching += 1;
                // Second order in the point's error (1e-6 R): the chord of nearly parallel
                // surfaces moves little when its foot slides.
                assert!(
                    (o.overlap - n.overlap).abs() < 1e-8 * s.big_r,
                    "pose {i}: overlap {} against {}",
                    n.overlap,
                    o.overlap
                );
                assert!((o.normal - n.normal).norm() < 1e-5, "pose {i}: normal");
                assert!(
                    (o.point - n.point).norm() < 4e-6 * s.big_r,
                    "pose {i}: point"
                );
            }
            (None, None) => {}
            (o, n) => panic!("pose {i}: touching {} against {}", n.is_some(), o.is_some()),
        }
    }
    assert!(touching > 1000, "{touching} of 2000 poses touching");
}

/// A grain against a plane wall: the face contact from a warm Newton solve (on the placed
/// grain and the half-space) against a cold interior-point one, over grains pressed into
/// the wall at random depths and orientations.
#[test]
fn newton_face_detection_gives_the_interior_point_contact() {
    use aor_campaign::dem::potential::wall_contact::detect_wall;
    use aor_campaign::dem::walls::{Wall, WallShape};
    let s = PotentialShape::jgs_tetra_pp();
    let wall = Wall::new(
        "floor",
        WallShape::Plane {
            normal: Vector3::z(),
        },
        Vector3::zeros(),
    );
    let bound = 1.2 * s.big_r;
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut touching = 0;
    for i in 0..2000 {
        let p = Posed {
            shape: &s,
            center: Vector3::new(1e-3, 2e-3, rng.random_range(0.2..1.1) * s.big_r),
            orientation: random_rotation(&mut rng),
        };
        let old = detect_wall(&p, bound, &wall, None, Solver::InteriorPoint).unwrap();
        let Some(m) = old.minimax else { continue };
        let warm = Start {
            point: m.point + unit(&mut rng) * (1e-4 * s.big_r),
            lambda_a: Some(m.lambda_a),
        };
        let new = detect_wall(&p, bound, &wall, Some(warm), Solver::Newton).unwrap();
        let n = new.minimax.expect("a face solve");
        assert!(
            (n.point - m.point).norm() < 4e-6 * s.big_r,
            "pose {i}: point {:e} R off",
            (n.point - m.point).norm() / s.big_r
        );
        match (old.touch, new.touch) {
            (Some(o), Some(t)) => {
                touching += 1;
                assert!(
                    (o.overlap - t.overlap).abs() < 1e-9 * s.big_r,
                    "pose {i}: overlap {} against {}",
                    t.overlap,
                    o.overlap
                );
                assert!((o.normal - t.normal).norm() < 1e-12, "pose {i}: normal");
                assert!(
                    (o.point - t.point).norm() < 4e-6 * s.big_r,
                    "pose {i}: point"
                );
            }
            (None, None) => {}
            (o, t) => panic!("pose {i}: touching {} against {}", t.is_some(), o.is_some()),
        }
    }
    assert!(touching > 500, "{touching} of 2000 poses touching");
}

/// One step of a settled packing from the same state with either solver: every grain's
/// force agrees to 1e-9 of the largest (about 5e-12 seen: the contacts' geometry differs by
/// the solvers' tolerances, about 1e-6 R in the point and far less in the overlap), so the
/// solvers differ by perturbations near rounding, not in their physics.
#[test]
fn one_step_from_the_same_state_gives_the_same_forces_with_either_solver() {
    use aor_campaign::bench::{Settle, potential_packing_box, settle_packing};
    let settle = Settle {
        ke_ratio: 1e-2,
        max_time_s: 0.3,
        rest_ratio: 1e-3,
        rest_max_time_s: 0.0,
    };
    let w =
        settle_packing(potential_packing_box(60, 3), 60, 3, settle, |_, _, _| {}).expect("settles");
    let step = |solver: Solver| {
        let mut w = w.clone();
        w.set_potential_solver(solver);
        w.run(1).unwrap();
        w.bodies().force.clone()
    };
    let (ip, newton) = (step(Solver::InteriorPoint), step(Solver::Newton));
    let largest = ip.iter().map(|f| f.norm()).fold(0.0, f64::max);
    assert!(largest > 0.0);
    for (k, (a, b)) in ip.iter().zip(&newton).enumerate() {
        assert!(
            (a - b).norm() <= 1e-9 * largest,
            "grain {k}: {a:?} against {b:?} (largest {largest:e})"
        );
    }
}
