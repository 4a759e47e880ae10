//! Minimal bounding boxes and Zingg's ratios (docs/physics.md#shape-indices) against
//! boxes known in closed form, the study's two grains against their symmetry, and a
//! brute-force orientation scan.

use aor_campaign::dem::potential::PotentialGrain;
use aor_campaign::dem::shape::{JGS_CLUMP_RADIUS, JGS_SPHERE_RADIUS, jgs_tetra_directions};
use aor_campaign::dem::shape_indices::{
    OrientedBox, ShapeIndices, clump_box, minimal_bounding_box,
};
use aor_campaign::dem::{ClumpTemplate, MemberSphere};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A clump's extents are exact, so a box the search finds at the optimum orientation is
/// exact up to rounding and the pattern search's final step (1e-10 rad).
const EXACT: f64 = 1e-9;

fn clump(spheres: &[(Vector3<f64>, f64)]) -> ClumpTemplate {
    ClumpTemplate::from_spheres("test", spheres).expect("valid clump")
}

#[test]
fn a_sphere_is_a_cube_of_its_diameter() {
    let r = 2.5e-3;
    let s = ShapeIndices::of_clump(&ClumpTemplate::sphere(r).unwrap());
    for d in s.box_dims {
        assert!(rel(d, 2.0 * r) < EXACT, "side {d:e}");
    }
    for v in [s.elongation, s.flatness, s.aspect_ratio] {
        assert!((v - 1.0).abs() < EXACT, "index {v}");
    }
}

#[test]
fn a_dimer_is_twice_as_long_as_wide() {
    let r = 1e-3;
    let t = clump(&[
        (Vector3::new(0.3e-3, -r, 0.1e-3), r),
        (Vector3::new(0.3e-3, r, 0.1e-3), r),
    ]);
    let s = ShapeIndices::of_clump(&t);
    let want = [4.0 * r, 2.0 * r, 2.0 * r];
    for (d, w) in s.box_dims.iter().zip(want) {
        assert!(rel(*d, w) < EXACT, "sides {:?}", s.box_dims);
    }
    assert!((s.elongation - 0.5).abs() < EXACT);
    assert!((s.flatness - 1.0).abs() < EXACT);
    assert!((s.aspect_ratio - 0.5).abs() < EXACT);
}

/// Three touching spheres of radius `r` on a triangle of side `s = 2r`: the box is flush
/// with the plane (thickness `2r`, the least width of the cluster) and in the plane with a
/// triangle edge (`s + 2r` by `s sqrt(3)/2 + 2r`, the smaller of the two in-plane rectangle
/// families), so flatness is `2 / (2 + sqrt(3))`.
#[test]
fn a_flat_triangle_has_its_analytic_flatness() {
    let r = 1e-3;
    let s = 2.0 * r;
    let h = s * 3f64.sqrt() / 2.0;
    let rot = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
    let t = clump(&[
        (rot * Vector3::new(0.0, 0.0, 0.0), r),
        (rot * Vector3::new(s, 0.0, 0.0), r),
        (rot * Vector3::new(s / 2.0, h, 0.0), r),
    ]);
    let got = ShapeIndices::of_clump(&t);
    let want = ShapeIndices::of_dims([s + 2.0 * r, h + 2.0 * r, 2.0 * r]);
    println!("triangle: {got:?}");
    for (d, w) in got.box_dims.iter().zip(want.box_dims) {
        assert!(
            rel(*d, w) < EXACT,
            "sides {:?} want {:?}",
            got.box_dims,
            want.box_dims
        );
    }
    assert!(rel(got.flatness, 2.0 / (2.0 + 3f64.sqrt())) < EXACT);
    assert!(rel(got.elongation, (2.0 + 3f64.sqrt()) / 4.0) < EXACT);
}

/// A box's corners, face points and interior points, rotated and moved: the hull is the
/// box, a facet normal is a box axis, and the box comes back to rounding.
#[test]
fn a_rotated_box_point_set_gives_back_its_sides() {
    let (a, b, c) = (3.7e-3, 2.1e-3, 0.9e-3);
    let rot = UnitQuaternion::from_euler_angles(0.41, 1.23, -2.05);
    let shift = Vector3::new(0.02, -0.01, 0.005);
    let mut points = Vec::new();
    for i in 0..=4 {
        for j in 0..=4 {
            for k in 0..=4 {
                let f = |n: i32| n as f64 / 4.0 - 0.5;
                points.push(Vector3::new(a * f(i), b * f(j), c * f(k)));
            }
        }
    }
    let points: Vec<_> = points.iter().map(|p| rot * p + shift).collect();
    let bx = minimal_bounding_box(&points);
    for (d, w) in bx.dims.iter().zip([a, b, c]) {
        assert!(rel(*d, w) < 1e-9, "sides {:?}", bx.dims);
    }
    assert!((bx.center - shift).norm() < 1e-12, "centre {:?}", bx.center);
    assert!((bx.axes[0].dot(&(rot * Vector3::x())).abs() - 1.0).abs() < 1e-9);
}

/// The study's clump: the four centres are alternate corners of a cube of side `2a/sqrt(3)`
/// whose axes join the midpoints of opposite tetrahedron edges, the directions of the
/// tetrahedron's least width. Each side of a box is the centres' width plus `2 r_s`, and
/// each is least along those axes: the box is the cube of side `2a/sqrt(3) + 2 r_s`.
#[test]
fn jgs_tetra_box_is_the_cube_on_its_two_fold_axes() {
    let a = JGS_CLUMP_RADIUS - JGS_SPHERE_RADIUS;
    let side = 2.0 * a / 3f64.sqrt() + 2.0 * JGS_SPHERE_RADIUS;
    let s = ShapeIndices::of_clump(&ClumpTemplate::jgs_tetra());
    println!("jgs-tetra: {s:?} (cube side {side:e})");
    for d in s.box_dims {
        assert!(rel(d, side) < EXACT, "side {d:e} want {side:e}");
    }
    assert!((s.flatness - 1.0).abs() < EXACT && (s.elongation - 1.0).abs() < EXACT);
}

/// The potential particle shares the tetrahedron's symmetry and is strictly convex
/// (`k > 0`): its support point along a two-fold axis is unique, so fixed by the half turn
/// about that axis, so on the axis, at `ray_distance`. Its box is the cube on those axes,
/// with sides `2 rho(e)`; the support is found to about 1e-16 relative and the orientation
/// search stops at 1e-8 rad, where the volume is flat to second order.
#[test]
fn jgs_tetra_pp_box_is_the_cube_on_its_two_fold_axes() {
    let g = PotentialGrain::jgs_tetra_pp();
    let d = jgs_tetra_directions();
    let started = std::time::Instant::now();
    let s = ShapeIndices::of_potential(&g);
    println!("jgs-tetra-pp: {s:?} in {:?}", started.elapsed());
    for k in 1..4 {
        let e = (d[0] + d[k]).normalize();
        let side = 2.0 * g.shape.ray_distance(&e);
        assert!(
            rel(s.box_dims[k - 1], side) < 1e-9,
            "side {:e} want {side:e}",
            s.box_dims[k - 1]
        );
    }
    let clump = ShapeIndices::of_clump(&ClumpTemplate::jgs_tetra());
    println!(
        "pp box / clump box: {:.5}",
        s.box_dims[0] / clump.box_dims[0]
    );
}

/// The least volume over a grid of 24 x 12 x 24 ZYZ Euler angles (6912 orientations).
fn scanned_volume(t: &ClumpTemplate) -> f64 {
    let extent = |u: &Vector3<f64>| {
        t.members
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
                let c = m.offset.dot(u);
                (lo.min(c - m.radius), hi.max(c + m.radius))
            })
    };
    let mut best = f64::INFINITY;
    for i in 0..24 {
        for j in 0..12 {
            for k in 0..24 {
                let step = std::f64::consts::PI / 12.0;
                let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), i as f64 * step)
                    * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), j as f64 * step)
                    * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), k as f64 * step);
                let axes = [q * Vector3::x(), q * Vector3::y(), q * Vector3::z()];
                best = best.min(OrientedBox::along(axes, &extent).volume());
            }
        }
    }
    best
}

/// `n` spheres of radius 0.4 to 0.8 mm with centres in an ellipsoid of semi-axes 6, 3 and
/// 1.5 mm, drawn by a fixed linear congruential generator.
fn blob(n: usize) -> ClumpTemplate {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut draw = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut members = Vec::with_capacity(n);
    while members.len() < n {
        let p = Vector3::new(2.0 * draw() - 1.0, 2.0 * draw() - 1.0, 2.0 * draw() - 1.0);
        if p.norm() <= 1.0 {
            members.push(MemberSphere {
                offset: Vector3::new(6e-3 * p.x, 3e-3 * p.y, 1.5e-3 * p.z),
                radius: 0.4e-3 + 0.4e-3 * draw(),
            });
        }
    }
    // Only the members matter to the box; the mass properties are placeholders.
    ClumpTemplate {
        name: "blob".into(),
        members,
        volume: 1.0,
        principal_inertia_per_density: Vector3::repeat(1.0),
        inertia_per_density: Matrix3::identity(),
        principal_axes: UnitQuaternion::identity(),
        center_of_mass: Vector3::zeros(),
        bounding_radius: 1.0,
    }
}

/// No orientation of the scan beats the search (the scan's grid is 15 degrees, so it is an
/// upper bound on the minimum, and the search is held to it to 1e-12).
#[test]
fn no_scanned_orientation_beats_the_search() {
    let r = 1e-3;
    let triangle = clump(&[
        (Vector3::zeros(), r),
        (Vector3::new(2.0 * r, 0.0, 0.0), r),
        (Vector3::new(r, 3f64.sqrt() * r, 0.0), r),
    ]);
    for t in [ClumpTemplate::jgs_tetra(), triangle, blob(64)] {
        let found = clump_box(&t).volume();
        let scanned = scanned_volume(&t);
        println!("{}: search {found:e}, scan {scanned:e}", t.name);
        assert!(
            found <= scanned * (1.0 + 1e-12),
            "{}: {found:e} > {scanned:e}",
            t.name
        );
    }
}

/// `of_clump` runs once per grain per run: a 256-member clump takes well under a second
/// (checked in release builds; a debug build only prints it).
#[test]
fn a_256_member_clump_is_boxed_in_well_under_a_second() {
    let t = blob(256);
    let started = std::time::Instant::now();
    let s = ShapeIndices::of_clump(&t);
    let elapsed = started.elapsed();
    println!("256 members: {s:?} in {elapsed:?}");
    let scanned = scanned_volume(&t);
    let found: f64 = s.box_dims.iter().product();
    println!("256 members: search {found:e}, scan {scanned:e}");
    assert!(found <= scanned * (1.0 + 1e-12));
    if !cfg!(debug_assertions) {
        assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
    }
}
