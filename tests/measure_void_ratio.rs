//! Void ratio by the reference, sub-volume and tetrahedra methods on packings whose answer
//! is known: simple cubic (e = 6/pi - 1) and face-centred cubic (e = 3 sqrt(2)/pi - 1 =
//! 0.3505) lattices of touching spheres.
//!
//! Monte Carlo tolerances: each method reports the standard error of its estimate
//! (binomial per sampled particle or tetrahedron); a test accepts 4 of those standard errors
//! (a false failure once in about 16,000 runs) and also bounds the reported error from
//! above, so a wrongly large error estimate cannot make the test pass.

mod common;
use common::in_pool;

use aor_campaign::measure::particles::{body_aabb, body_contains};
use aor_campaign::measure::{
    SubVolumeShape, reference_void_ratio, subvolume_void_ratio, tetrahedra_void_ratio,
};
use common::*;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const E_SC: f64 = 6.0 / PI - 1.0;
fn e_fcc() -> f64 {
    3.0 * 2f64.sqrt() / PI - 1.0
}

fn assert_within_mc(e: f64, std: f64, exact: f64, max_std: f64, extra: f64, what: &str) {
    assert!(
        std > 0.0 && std < max_std,
        "{what}: reported standard error {std} not in (0, {max_std})"
    );
    assert!(
        (e - exact).abs() < 4.0 * std + extra,
        "{what}: e = {e}, exact {exact}, 4 sigma = {}",
        4.0 * std
    );
}

/// `C` whose sub-box spans `periods` lattice periods (of 2) of an `n^3` simple cubic
/// packing of unit spheres: the sample's box is `2n` wide, the sub-box `(2C - 1) 2n`. With
/// `n` odd and `periods` even its faces pass through sphere centres.
fn c_for_periods(n: usize, periods: usize) -> f64 {
    0.5 + periods as f64 / (2.0 * n as f64)
}

#[test]
fn simple_cubic_reference_is_exact() {
    // n^3 touching spheres fill a box of (2 n r)^3: e = 6/pi - 1 to rounding.
    let e = reference_void_ratio(&simple_cubic(11, 1e-3)).unwrap();
    assert!((e - E_SC).abs() < 1e-12, "{e}");
}

#[test]
fn simple_cubic_sub_volume_box() {
    // n = 11 unit spheres, centres 0, 2, ..., 20: the sub-box spanning 6 periods is
    // [4, 16]^3, faces through sphere centres. Any box of whole periods holds exactly the
    // lattice's solid fraction, so the only error is Monte Carlo: 218 half- or quarter-cut
    // spheres with N_mc = 1000 give about 0.003 on e.
    let bodies = simple_cubic(11, 1.0);
    let r =
        subvolume_void_ratio(&bodies, SubVolumeShape::Box, c_for_periods(11, 6), 1000, 1).unwrap();
    assert_eq!((r.whole_particles, r.sampled_particles), (125, 218));
    assert!((r.sub_volume - 1728.0).abs() < 1e-9);
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        E_SC,
        0.005,
        0.0,
        "SC box",
    );
}

#[test]
fn simple_cubic_sub_volume_half_parallelepiped() {
    // n = 21, a sub-box of 12 periods with faces through centres. The point reflection
    // through the sub-box centre maps the lattice onto itself and one half-parallelepiped
    // onto the other, so each half holds exactly half the solid: the exact e again, with
    // the Monte Carlo error of the ~1600 cut spheres (about 0.0013).
    let bodies = simple_cubic(21, 1.0);
    let r = subvolume_void_ratio(
        &bodies,
        SubVolumeShape::HalfParallelepiped,
        c_for_periods(21, 12),
        1000,
        2,
    )
    .unwrap();
    assert!((r.sub_volume - 0.5 * 24f64.powi(3)).abs() < 1e-9);
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        E_SC,
        0.002,
        0.0,
        "SC prism",
    );
}

#[test]
fn simple_cubic_sub_volume_cone() {
    // n = 31, base and apex planes through sphere centres (symmetry planes of the lattice:
    // no bias from them). The cone's curved side is not a lattice symmetry: its
    // discreteness adds a small bias, observed below 0.003 for n >= 21 across seeds, hence
    // 4 sigma (sigma about 0.001) + 0.003.
    let bodies = simple_cubic(31, 1.0);
    let r = subvolume_void_ratio(
        &bodies,
        SubVolumeShape::Cone,
        c_for_periods(31, 18),
        1000,
        3,
    )
    .unwrap();
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        E_SC,
        0.0015,
        0.003,
        "SC cone",
    );
}

#[test]
fn simple_cubic_tetrahedra() {
    // The tetrahedra tile the convex hull of the centres, the box [0, 20]^3 whose faces are
    // lattice symmetry planes: its solid fraction is the lattice's. Flat tetrahedra of the
    // cospherical lattice must be dropped without losing volume (1e-9 relative). 6000
    // tetrahedra with 100 points: sigma about 0.0023.
    let r = tetrahedra_void_ratio(&simple_cubic(11, 1.0), 100, 4).unwrap();
    assert!(
        (r.total_volume / 8000.0 - 1.0).abs() < 1e-9,
        "{}",
        r.total_volume
    );
    assert!(
        r.n_flat_dropped > 0,
        "a cubic lattice gives flat tetrahedra to drop"
    );
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        E_SC,
        0.004,
        0.0,
        "SC tetrahedra",
    );
}

#[test]
fn face_centred_cubic_sub_volume_box() {
    // m = 6 cubic cells of side a = 2 sqrt(2) (unit spheres). The sample's box is 6a + 2
    // wide; C is chosen so that the sub-box spans 4 cells, [a, 5a]^3, faces on lattice
    // planes: whole periods, so the exact e up to Monte Carlo (sigma about 0.002). (The
    // reference method does not apply: the bounding box of an FCC block is not a period.)
    let a = 2.0 * 2f64.sqrt();
    let bodies = face_centred_cubic(6, 1.0);
    let c = 0.5 + 0.5 * 4.0 * a / (6.0 * a + 2.0);
    let r = subvolume_void_ratio(&bodies, SubVolumeShape::Box, c, 1000, 5).unwrap();
    assert!((r.sub_volume / (4.0 * a).powi(3) - 1.0).abs() < 1e-12);
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        e_fcc(),
        0.004,
        0.0,
        "FCC box",
    );
}

#[test]
fn face_centred_cubic_tetrahedra() {
    // The hull of the centres is the cube [0, 6a]^3 (faces are mirror planes of the
    // lattice): the exact FCC e up to Monte Carlo, sigma about 0.0011.
    let a = 2.0 * 2f64.sqrt();
    let r = tetrahedra_void_ratio(&face_centred_cubic(6, 1.0), 100, 6).unwrap();
    assert!((r.total_volume / (6.0 * a).powi(3) - 1.0).abs() < 1e-9);
    assert!((e_fcc() - 0.3505).abs() < 1e-4);
    assert_within_mc(
        r.void_ratio,
        r.void_ratio_mc_std,
        e_fcc(),
        0.002,
        0.0,
        "FCC tetrahedra",
    );
}

#[test]
fn clump_inside_test_is_the_union_of_its_spheres() {
    // Monte Carlo volume of one tetra clump from the point-in-particle test: the union
    // volume 3.3304e-7 m^3 (docs/physics.md#the-grain), not the 4.9965e-7 of the summed
    // spheres. 400k points, hit fraction about 0.35 of the box: relative sigma 0.2 %,
    // tolerance 1 %.
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -1.1, 0.7));
    let clump = tetra_clump(0, Point3::new(0.01, 0.02, 0.03), &q);
    let bb = body_aabb(&clump);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let n = 400_000;
    let hits = (0..n)
        .filter(|_| {
            let u = Vector3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            );
            body_contains(&clump, &(bb.min + bb.extent().component_mul(&u)))
        })
        .count();
    let v = bb.volume() * hits as f64 / n as f64;
    assert!((v / CLUMP_VOLUME - 1.0).abs() < 0.01, "{v}");
}

#[test]
fn monte_carlo_does_not_depend_on_the_thread_count() {
    // Per-particle and per-tetrahedron streams of one seed and sums in a fixed order: the
    // same bits on 1 and 3 threads; another seed gives another estimate.
    let bodies = packed_clumps(3, 0.0095, 11);
    let tet = |seed| tetrahedra_void_ratio(&bodies, 50, seed).unwrap().void_ratio;
    let sub = |seed| {
        subvolume_void_ratio(&bodies, SubVolumeShape::Box, 0.8, 50, seed)
            .unwrap()
            .void_ratio
    };
    assert_eq!(
        in_pool(1, || tet(1)).to_bits(),
        in_pool(3, || tet(1)).to_bits()
    );
    assert_eq!(
        in_pool(1, || sub(1)).to_bits(),
        in_pool(3, || sub(1)).to_bits()
    );
    assert_ne!(tet(1), tet(2));
    assert_ne!(sub(1), sub(2));
}

#[test]
fn sub_volume_scatters_at_small_c() {
    // One packed sample of tetra clumps, N_mc = 100, 12 Monte Carlo seeds. At C = 0.55 the
    // sub-box is a tenth of the sample across: about one clump, all of it cut, so the
    // estimate scatters; at C = 0.8 most clumps inside are whole. The spread (standard
    // deviation over seeds) at 0.55 must exceed 3 times the one at 0.8 (about 30x on the
    // sample of examples/measure_figures.rs: the relative error grows as the inverse square
    // of the sub-box size).
    let bodies = packed_clumps(5, 0.0095, 1);
    let spread = |c: f64| {
        let e: Vec<f64> = (0..12)
            .map(|seed| {
                subvolume_void_ratio(&bodies, SubVolumeShape::Box, c, 100, seed)
                    .unwrap()
                    .void_ratio
            })
            .collect();
        let m = e.iter().sum::<f64>() / e.len() as f64;
        (e.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt()
    };
    let (small, usual) = (spread(0.55), spread(0.8));
    assert!(
        small > 3.0 * usual,
        "spread at C = 0.55: {small}, at 0.8: {usual}"
    );
}
