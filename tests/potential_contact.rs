//! Potential-particle contact detection against brute force: the minimax point and value
//! agree with a dense sampling of `max(f_A, f_B)`, the overlap with a dense sampling of the
//! chord, and no solve fails (checks in `verify::pp_poses`).

use aor_campaign::dem::potential::{Posed, PotentialShape, Solver, Start, detect};
use aor_campaign::verify::pp_poses::{check_pose, random_rotation};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

proptest! {
    // A fixed seed: the same 2,000 poses on every run, so that CI cannot fail by the draw
    // (a random draw found the pose below, which the solver did not resolve then).
    #![proptest_config(ProptestConfig {
        cases: 2000,
        rng_seed: proptest::test_runner::RngSeed::Fixed(9),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// 2,000 poses with 12^3 samples zoomed 10 times (about 1e-3 of a grid cell at the end).
    #[test]
    fn minimax_point_and_overlap_agree_with_brute_force(seed in any::<u64>()) {
        check_pose(seed, 12, 10, 4001).map_err(TestCaseError::fail)?;
    }
}

/// A pose the minimax solver did not resolve (found by a random draw on 2026-12-17:
/// `NotConverged { iterations: 99, gap: 1.0e-5, dual_residual: 0.040 }`, the iterate stuck
/// against one constraint's boundary); it converges since a failed solve restarts where it
/// stopped (`minimax::minimise_max`).
#[test]
fn minimax_resolves_the_pose_of_seed_10778105299225258851() {
    check_pose(10778105299225258851, 12, 10, 4001).unwrap();
}

/// The long version: 20,000 poses, 24^3 samples, finer chords (`cargo test -- --ignored`).
#[test]
#[ignore]
fn minimax_brute_force_long() {
    for seed in 0..20_000u64 {
        check_pose(seed, 24, 12, 40_001).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    }
}

/// Two spheres (k = 1): overlap and point are exact, `R_a + R_b - d` and the mid-chord.
#[test]
fn k_one_overlap_is_exact() {
    let s0 = PotentialShape::jgs_tetra_pp();
    let planes: Vec<_> = s0.planes.iter().map(|p| (p.normal, p.distance)).collect();
    let s = PotentialShape::new("k1", &planes, s0.r, s0.big_r, 1.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let (qa, qb) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let dir = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let d = 2.0 * s.big_r * rng.random_range(0.7..0.99999);
        let a = Posed {
            shape: &s,
            center: Vector3::zeros(),
            orientation: qa,
        };
        let b = Posed {
            shape: &s,
            center: dir * d,
            orientation: qb,
        };
        let det = detect(
            &a,
            &b,
            Start {
                point: dir * (0.5 * d),
                lambda_a: None,
            },
            Solver::default(),
        )
        .unwrap();
        let t = det.touch.expect("overlapping spheres");
        // 1e-9 relative: the root finder's 1e-14 and the minimiser's sqrt(gap) ~ 1e-6 of R
        // only enter at second order in the chord of two equal spheres.
        assert!(
            (t.overlap - (2.0 * s.big_r - d)).abs() < 1e-9 * s.big_r,
            "overlap"
        );
        assert!((t.normal - dir).norm() < 1e-6);
        assert!((t.point - dir * (0.5 * d)).norm() < 1e-9 * s.big_r);
    }
}
