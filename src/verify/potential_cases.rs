//! Verification of the potential-particle model (docs/physics.md#the-potential-particle).

use super::CaseResult;
use super::pp_poses::check_pose;
use crate::dem::potential::{PotentialGrain, PotentialShape};
use crate::dem::{ClumpTemplate, ContactModel, DampingRecipe, Params, World};
use nalgebra::{UnitQuaternion, Vector3};

const KN: f64 = 1200.0;
const RHO: f64 = 943.0;

/// Normal force against time of a head-on collision of two equal bodies of `world`'s
/// template 0 and radius `radius`, starting two steps short of touching at `speed`.
fn force_curve(mut w: World, radius: f64, speed: f64) -> Vec<f64> {
    let dt = w.params().dt;
    let id = UnitQuaternion::identity();
    let half = Vector3::new(0.5 * speed, 0.0, 0.0);
    let gap = speed * dt * 2.5;
    w.add_body(0, RHO, Vector3::zeros(), id, half, Vector3::zeros());
    w.add_body(
        0,
        RHO,
        Vector3::new(2.0 * radius + gap, 0.0, 0.0),
        id,
        -half,
        Vector3::zeros(),
    );
    let mut curve = Vec::new();
    for _ in 0..2000 {
        w.step().expect("a binary collision is stable");
        let f = w.contacts().map(|c| c.normal_force).sum::<f64>();
        curve.push(f);
        if f == 0.0 && curve.iter().any(|&v| v > 0.0) {
            break;
        }
    }
    curve
}

fn params(dt: f64) -> Params {
    let mut model = ContactModel::fixed(KN, 0.2, 0.0, 0.0, 0.8);
    model.damping = DampingRecipe::Ratio;
    Params {
        dt,
        gravity: Vector3::zeros(),
        contact: model,
        ..Params::default()
    }
}

/// With `k = 1` a potential particle (the study's planes kept, ignored by the weight) is a
/// sphere of radius `R`: its head-on collision gives the clump spheres' force curve, step by
/// step, with the damping-ratio recipe, for 0.01, 0.1 and 1 m/s.
pub fn pp_sphere_collision() -> CaseResult {
    let s0 = PotentialShape::jgs_tetra_pp();
    let planes: Vec<_> = s0.planes.iter().map(|p| (p.normal, p.distance)).collect();
    let shape = PotentialShape::new("pp-k1", &planes, s0.r, s0.big_r, 1.0).expect("valid");
    let grain = PotentialGrain::new(shape, &[]).expect("centred");
    let sphere = ClumpTemplate::sphere(s0.big_r).expect("valid");
    let t_ref = (RHO * sphere.volume / KN).sqrt();
    let dt = 0.02 * t_ref;
    let mut worst = (0.0f64, 0.0);
    for v in [0.01, 0.1, 1.0] {
        let pp = force_curve(
            World::potential(params(dt), vec![grain.clone()]),
            s0.big_r,
            v,
        );
        let cl = force_curve(World::new(params(dt), vec![sphere.clone()]), s0.big_r, v);
        let peak = cl.iter().copied().fold(0.0, f64::max);
        let n = pp.len().max(cl.len());
        let at = |c: &[f64], i: usize| c.get(i).copied().unwrap_or(0.0);
        let diff = (0..n)
            .map(|i| (at(&pp, i) - at(&cl, i)).abs())
            .fold(0.0, f64::max);
        if diff / peak >= worst.0 {
            worst = (diff / peak, v);
        }
    }
    CaseResult {
        case: "pp-sphere-collision".into(),
        expected: 0.0,
        measured: worst.0,
        tolerance: 1e-2,
        pass: worst.0 <= 1e-2,
        detail: format!(
            "k = 1 potential particles against clump spheres of radius R = {:.4e} m, K_n {KN} N/m, \
             e_n 0.8 by the damping ratio, dt = t_ref/50: largest force difference over the \
             collision as a fraction of the peak force (absolute), worst at {} m/s",
            s0.big_r, worst.1
        ),
    }
}

/// Minimax point, value and overlap of 300 random poses against dense sampling (the
/// property test runs 2,000, its ignored long version 20,000); any failure fails the case.
pub fn pp_minimax_brute_force() -> CaseResult {
    let n = 300;
    let failures: Vec<String> = (0..n)
        .filter_map(|seed| {
            check_pose(seed, 12, 10, 4001)
                .err()
                .map(|e| format!("seed {seed}: {e}"))
        })
        .collect();
    CaseResult {
        case: "pp-minimax-brute-force".into(),
        expected: 0.0,
        measured: failures.len() as f64,
        tolerance: 0.0,
        pass: failures.is_empty(),
        detail: format!(
            "{n} poses (random, edge-edge, vertex-vertex, vertex-face; gaps -0.3..0.05 r): poses \
             failing a check (solver value above a sample by 1e-9, minimiser outside the \
             strong-convexity bound, overlap off the sampled chord by 2 spacings, or a solver \
             failure){}",
            failures
                .first()
                .map_or(String::new(), |f| format!("; first: {f}"))
        ),
    }
}

/// A small settled pile of potential particles in a box: every solve is counted, and none
/// may stay unresolved (a failure retried cold is reported in the detail).
pub fn pp_solver_failures() -> CaseResult {
    let grain = PotentialGrain::jgs_tetra_pp();
    let t_ref = (RHO * grain.mass.volume / KN).sqrt();
    let mut p = params(0.3 * t_ref);
    p.gravity = Vector3::new(0.0, 0.0, -9.81);
    p.local_damping = 0.3;
    let mut w = World::potential(p, vec![grain]);
    for wall in crate::dem::walls::open_box(0.03) {
        w.add_wall(wall);
    }
    let mut k = 0;
    for i in 0..3 {
        for j in 0..3 {
            for l in 0..3 {
                let x = Vector3::new(
                    0.006 + 0.009 * i as f64,
                    0.006 + 0.009 * j as f64,
                    0.006 + 0.0105 * l as f64,
                );
                let q = UnitQuaternion::from_scaled_axis(Vector3::new(
                    0.3 * k as f64,
                    1.1,
                    -0.7 * k as f64,
                ));
                w.add_body(0, RHO, x, q, Vector3::zeros(), Vector3::zeros());
                k += 1;
            }
        }
    }
    let ok = w.run(3000).is_ok();
    let s = w.potential_stats().expect("potential world");
    CaseResult {
        case: "pp-solver-failures".into(),
        expected: 0.0,
        measured: s.unresolved as f64 + if ok { 0.0 } else { 1.0 },
        tolerance: 0.0,
        pass: ok && s.unresolved == 0,
        detail: format!(
            "27 grains settling in a 3 cm box for 3000 steps: {} solves, {:.1} iterations per \
             solve, {} warm-start failures retried cold, {} unresolved; run {}",
            s.detections,
            s.iterations as f64 / s.detections.max(1) as f64,
            s.failures,
            s.unresolved,
            if ok { "stable" } else { "unstable" }
        ),
    }
}
