//! Potential-particle contact detection against brute force: random poses of two
//! `jgs-tetra-pp` grains (random, near-touching, edge-to-edge, vertex-to-vertex and
//! vertex-to-face) and the checks of a solve against a dense sampling of `max(f_A, f_B)`.
//! Used by the `pp-minimax-brute-force` case and by the property test.

use crate::dem::potential::{Posed, PotentialShape, Solver, Start, detect};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn ensure(ok: bool, why: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(why()) }
}

pub fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    UnitQuaternion::from_scaled_axis(axis.normalize() * rng.random_range(0.0..std::f64::consts::PI))
}

/// Directions (particle frame) of the tetrahedron's vertices and edge midpoints.
fn features(kind: u32) -> Vec<Vector3<f64>> {
    let v = crate::dem::shape::jgs_tetra_directions();
    match kind {
        0 => v.to_vec(),
        _ => {
            let mut e = Vec::new();
            for i in 0..4 {
                for j in i + 1..4 {
                    e.push((v[i] + v[j]).normalize());
                }
            }
            e
        }
    }
}

/// `q` turning the particle-frame `local` onto the world `dir`, twisted at random about it.
fn facing(local: Vector3<f64>, dir: Vector3<f64>, rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let to = UnitQuaternion::rotation_between(&local, &dir).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    let twist = UnitQuaternion::from_scaled_axis(dir * rng.random_range(0.0..6.3));
    twist * to
}

/// A pose of B relative to A (at the origin): the kind of encounter and a gap in units of
/// `r` from deep overlap to slightly apart, placed by bisection on the centre distance
/// along a random direction until the sampled surfaces meet at that gap.
pub fn pose(
    seed: u64,
    s: &PotentialShape,
) -> (UnitQuaternion<f64>, UnitQuaternion<f64>, Vector3<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dir = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    let kind = rng.random_range(0..4u32);
    let (qa, qb) = match kind {
        // Edge to edge, vertex to vertex, vertex to face; or fully random.
        0 => {
            let e = features(1);
            let (ea, eb) = (e[rng.random_range(0..6)], e[rng.random_range(0..6)]);
            (facing(ea, dir, &mut rng), facing(eb, -dir, &mut rng))
        }
        1 => {
            let v = features(0);
            (
                facing(v[rng.random_range(0..4)], dir, &mut rng),
                facing(v[rng.random_range(0..4)], -dir, &mut rng),
            )
        }
        2 => {
            let v = features(0);
            let face = -v[rng.random_range(0..4)];
            (
                facing(v[rng.random_range(0..4)], dir, &mut rng),
                facing(face, -dir, &mut rng),
            )
        }
        _ => (random_rotation(&mut rng), random_rotation(&mut rng)),
    };
    // Touching distance along `dir`: the sum of the two extents along the line of centres
    // is a first guess; the gap is then set relative to it (negative: overlap).
    let reach_a = s.ray_distance(&(qa.inverse() * dir));
    let reach_b = s.ray_distance(&(qb.inverse() * -dir));
    let gap = rng.random_range(-0.3..0.05) * s.r;
    (qa, qb, dir * (reach_a + reach_b + gap))
}

struct BruteForce {
    point: Vector3<f64>,
    value: f64,
}

/// Dense sampling of `F = max(f_A, f_B)` on an `n^3` grid over the box of half-size `half`
/// about `center`, zoomed about the best sample (half-size to two grid spacings) `levels`
/// times.
fn brute_force(
    a: &Posed,
    b: &Posed,
    center: Vector3<f64>,
    half: f64,
    n: usize,
    levels: usize,
) -> BruteForce {
    let f = |x: &Vector3<f64>| a.value(x).max(b.value(x));
    let (mut c, mut h) = (center, half);
    let mut best = BruteForce {
        point: c,
        value: f(&c),
    };
    for _ in 0..levels {
        let step = 2.0 * h / (n - 1) as f64;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let x =
                        c + Vector3::new(i as f64, j as f64, k as f64) * step - Vector3::repeat(h);
                    let v = f(&x);
                    if v < best.value {
                        best = BruteForce { point: x, value: v };
                    }
                }
            }
        }
        c = best.point;
        h = 2.0 * step;
    }
    best
}

/// Interval of `s` where `g(x + s dir) < 0`, by sampling `m` points over `[-reach, reach]`.
fn sampled_interval(
    g: impl Fn(&Vector3<f64>) -> f64,
    x: Vector3<f64>,
    dir: Vector3<f64>,
    reach: f64,
    m: usize,
) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..m {
        let s = -reach + 2.0 * reach * i as f64 / (m - 1) as f64;
        if g(&(x + dir * s)) < 0.0 {
            lo = lo.min(s);
            hi = hi.max(s);
        }
    }
    (lo, hi)
}

/// Checks the solve of pose `seed`: `n^3` samples zoomed `levels` times for the minimax,
/// `chord_samples` along the normal for the overlap.
pub fn check_pose(seed: u64, n: usize, levels: usize, chord_samples: usize) -> Result<(), String> {
    let s = PotentialShape::jgs_tetra_pp();
    let (qa, qb, cb) = pose(seed, &s);
    let a = Posed {
        shape: &s,
        center: Vector3::zeros(),
        orientation: qa,
    };
    let b = Posed {
        shape: &s,
        center: cb,
        orientation: qb,
    };
    let start = Start {
        point: cb * 0.5,
        lambda_a: None,
    };
    let det =
        detect(&a, &b, start, Solver::default()).map_err(|e| format!("solver failed: {e:?}"))?;
    let bf = brute_force(&a, &b, cb * 0.5, 5.1e-3, n, levels);
    let m = &det.minimax;
    // The solver's value is the minimum: never above a sample (1e-9: its gap tolerance
    // plus rounding of f near 1).
    ensure(m.value <= bf.value + 1e-9, || {
        format!("solver {} above sampled {}", m.value, bf.value)
    })?;
    // Strong convexity (modulus 2k/R^2) bounds the distance of any sample from the
    // minimiser by its excess value: |x - x*|^2 <= 2 (F(x) - F*) / modulus.
    let excess = (bf.value - m.value).max(0.0) + 1e-12;
    let bound = (2.0 * excess / s.convexity_modulus()).sqrt();
    ensure((bf.point - m.point).norm() <= bound, || {
        format!(
            "minimiser {:e} m apart, bound {:e}",
            (bf.point - m.point).norm(),
            bound
        )
    })?;
    // Touching exactly when the optimum is negative.
    ensure(det.touch.is_some() == (m.value < 0.0), || {
        "touching although the optimum is not negative".into()
    })?;
    if let Some(t) = det.touch {
        // The chord along the normal, sampled: the overlap within two sample spacings.
        let reach = 6e-3;
        let spacing = 2.0 * reach / (chord_samples - 1) as f64;
        let (a_lo, a_hi) =
            sampled_interval(|x| a.value(x), m.point, t.normal, reach, chord_samples);
        let (b_lo, b_hi) =
            sampled_interval(|x| b.value(x), m.point, t.normal, reach, chord_samples);
        let sampled = a_hi.min(b_hi) - a_lo.max(b_lo);
        ensure((sampled - t.overlap).abs() <= 2.0 * spacing, || {
            format!("overlap {:e} vs sampled {:e}", t.overlap, sampled)
        })?;
        ensure(t.overlap > 0.0, || "non-positive overlap".into())?;
        // The normal points from A to B, and the point lies on the chord through x*.
        ensure(t.normal.dot(&cb) > 0.0, || {
            "normal points from B to A".into()
        })?;
        ensure(
            (t.point - m.point).norm() <= 0.5 * t.overlap + 1e-12,
            || "contact point off the chord".into(),
        )?;
    }
    Ok(())
}
