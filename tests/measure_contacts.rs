//! Coordination numbers and the global stress tensor on hand-built states.

mod common;

use aor_campaign::measure::snapshot::{Contact, Other};
use aor_campaign::measure::{Snapshot, coordination, delaunay_volume, stress_state};
use common::*;
use nalgebra::{Point3, UnitQuaternion, Vector3};

#[test]
fn two_clumps_touching_through_two_sphere_pairs() {
    // Two grains, two sphere-pair contacts between them: Z = 2 * 2 / 2 = 2, clump-pair
    // Z = 2 * 1 / 2 = 1, and each has a single neighbour, so both are rattlers and Z
    // without rattlers is undefined. Exact counts.
    let q = UnitQuaternion::identity();
    let bodies = vec![
        tetra_clump(0, Point3::new(0.0, 0.0, 0.01), &q),
        tetra_clump(1, Point3::new(0.009, 0.0, 0.01), &q),
    ];
    let mut snap = snapshot(plane_strain(), bodies);
    for z in [0.008, 0.012] {
        snap.contacts.push(Contact {
            a: 0,
            b: Other::Body(1),
            point: Point3::new(0.0045, 0.0, z),
            force_on_a: Vector3::new(-0.01, 0.0, 0.0),
        });
    }
    let z = coordination(&snap).unwrap();
    assert_eq!(z.z, 2.0);
    assert_eq!(z.z_pairs, 1.0);
    assert_eq!(z.rattlers, 2);
    assert_eq!(z.z_no_rattlers, None);
    // A wall under grain 0 gives it a second distinct neighbour: grain 1 stays a rattler,
    // and grain 0 alone has no contact with another non-rattler: Z' = 0.
    snap.contacts.push(Contact {
        a: 0,
        b: Other::Wall(0),
        point: Point3::new(0.0, 0.0, 0.0),
        force_on_a: Vector3::new(0.0, 0.0, 0.02),
    });
    let z = coordination(&snap).unwrap();
    assert_eq!((z.rattlers, z.z_no_rattlers, z.z), (1, Some(0.0), 2.0));
}

/// Walls of the column: floor 0, side walls 1 (x = 0), 2 (x = L), 3 (y = 0), 4 (y = W).
const FLOOR: u32 = 0;

/// A simple cubic column of `nx * ny * nz` spheres at rest on the floor `z = 0` between
/// frictionless side walls that squeeze it with `fx` per row along x and `fy` per row along
/// y, and the grain–grain and wall forces that balance gravity and those loads.
fn static_column(nx: usize, ny: usize, nz: usize, r: f64, fx: f64, fy: f64) -> Snapshot {
    let idx = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let mut bodies = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = Point3::new(
                    r + 2.0 * r * i as f64,
                    r + 2.0 * r * j as f64,
                    r + 2.0 * r * k as f64,
                );
                bodies.push(sphere_body(bodies.len(), c, r));
            }
        }
    }
    let w = bodies[0].mass * G;
    let (l, depth) = (2.0 * r * nx as f64, 2.0 * r * ny as f64);
    let mut snap = snapshot(plane_strain(), bodies);
    let mut push = |a: usize, b: Other, point: Point3<f64>, f: Vector3<f64>| {
        snap.contacts.push(Contact {
            a,
            b,
            point,
            force_on_a: f,
        })
    };
    let centres: Vec<Point3<f64>> = (0..nx * ny * nz)
        .map(|n| {
            let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
            Point3::new(
                r + 2.0 * r * i as f64,
                r + 2.0 * r * j as f64,
                r + 2.0 * r * k as f64,
            )
        })
        .collect();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = centres[idx(i, j, k)];
                // Vertical: what is below carries the weight of the grain and those above.
                let carried = (nz - k) as f64 * w;
                if k == 0 {
                    push(
                        idx(i, j, k),
                        Other::Wall(FLOOR),
                        Point3::new(c.x, c.y, 0.0),
                        Vector3::new(0.0, 0.0, carried),
                    );
                } else {
                    let below = idx(i, j, k - 1);
                    push(
                        idx(i, j, k),
                        Other::Body(below),
                        c - Vector3::new(0.0, 0.0, r),
                        Vector3::new(0.0, 0.0, carried),
                    );
                }
                // Along x: the wall at x = 0 pushes +fx, neighbours pass it on, x = L pushes back.
                if i == 0 {
                    push(
                        idx(i, j, k),
                        Other::Wall(1),
                        Point3::new(0.0, c.y, c.z),
                        Vector3::new(fx, 0.0, 0.0),
                    );
                } else {
                    push(
                        idx(i, j, k),
                        Other::Body(idx(i - 1, j, k)),
                        c - Vector3::new(r, 0.0, 0.0),
                        Vector3::new(fx, 0.0, 0.0),
                    );
                }
                if i == nx - 1 {
                    push(
                        idx(i, j, k),
                        Other::Wall(2),
                        Point3::new(l, c.y, c.z),
                        Vector3::new(-fx, 0.0, 0.0),
                    );
                }
                if j == 0 {
                    push(
                        idx(i, j, k),
                        Other::Wall(3),
                        Point3::new(c.x, 0.0, c.z),
                        Vector3::new(0.0, fy, 0.0),
                    );
                } else {
                    push(
                        idx(i, j, k),
                        Other::Body(idx(i, j - 1, k)),
                        c - Vector3::new(0.0, r, 0.0),
                        Vector3::new(0.0, fy, 0.0),
                    );
                }
                if j == ny - 1 {
                    push(
                        idx(i, j, k),
                        Other::Wall(4),
                        Point3::new(c.x, depth, c.z),
                        Vector3::new(0.0, -fy, 0.0),
                    );
                }
            }
        }
    }
    snap
}

#[test]
fn static_column_between_frictionless_walls() {
    // sigma_zz = -M g z_G / V exactly (docs/physics.md#stress): the floor's forces act at z = 0 and
    // the frictionless side walls' have no z component, so only gravity is left in zz.
    // The side loads give sigma_xx = -ny nz fx L / V and sigma_yy = -nx nz fy W / V; the
    // balanced forces make the off-diagonal terms vanish. Tolerances: 1e-12 relative
    // (rounding); off-diagonal 1e-12 of |sigma_zz|.
    let (nx, ny, nz, r) = (4, 3, 5, 0.005);
    let (fx, fy) = (0.03, 0.05);
    let snap = static_column(nx, ny, nz, r, fx, fy);

    // The hand-built forces must balance on every grain, or the test proves nothing.
    let mut net: Vec<Vector3<f64>> = snap.bodies.iter().map(|b| snap.gravity * b.mass).collect();
    for c in &snap.contacts {
        net[c.a] += c.force_on_a;
        if let Other::Body(b) = c.b {
            net[b] -= c.force_on_a;
        }
    }
    let w = snap.bodies[0].mass * G;
    assert!(
        net.iter().all(|f| f.norm() < 1e-12 * w),
        "unbalanced column"
    );

    let st = stress_state(&snap).unwrap();
    let v = (2.0 * r).powi(3) * ((nx - 1) * (ny - 1) * (nz - 1)) as f64;
    assert!(
        (st.volume / v - 1.0).abs() < 1e-12,
        "Delaunay volume {} vs {v}",
        st.volume
    );
    let m: f64 = snap.bodies.iter().map(|b| b.mass).sum();
    let z_g = snap.bodies.iter().map(|b| b.mass * b.center.z).sum::<f64>() / m;
    let szz = -m * G * z_g / v;
    let sxx = -((ny * nz) as f64) * fx * (2.0 * r * nx as f64) / v;
    let syy = -((nx * nz) as f64) * fy * (2.0 * r * ny as f64) / v;
    let s = st.sigma;
    assert!((s[2][2] / szz - 1.0).abs() < 1e-12, "{} vs {szz}", s[2][2]);
    assert!((s[0][0] / sxx - 1.0).abs() < 1e-12 && (s[1][1] / syy - 1.0).abs() < 1e-12);
    for (i, j) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
        assert!(
            s[i][j].abs() < 1e-12 * szz.abs(),
            "sigma[{i}][{j}] = {}",
            s[i][j]
        );
    }
    // Soil-mechanics signs: compression positive, p > 0, principal values sorted.
    let mut principal = [-szz, -sxx, -syy];
    principal.sort_by(|a, b| b.total_cmp(a));
    assert!(
        (st.mean_stress / (-(szz + sxx + syy) / 3.0) - 1.0).abs() < 1e-12 && st.mean_stress > 0.0
    );
    for (got, want) in st.principal.iter().zip(&principal) {
        assert!((got / want - 1.0).abs() < 1e-9);
    }
    let (s1, s3) = (principal[0], principal[2]);
    let phi = ((s1 - s3) / (2.0 * (s1 * s3).sqrt())).atan().to_degrees();
    assert!((st.phi_mob_deg.unwrap() - phi).abs() < 1e-9);
    // The same: sin(phi_mob) = (s1 - s3) / (s1 + s3).
    assert!((phi.to_radians().sin() - (s1 - s3) / (s1 + s3)).abs() < 1e-12);

    // Every grain of the column touches at least two others or walls: no rattler.
    let z = coordination(&snap).unwrap();
    assert_eq!(z.rattlers, 0);
    // Grain-grain contacts: vertical nx ny (nz-1), along x (nx-1) ny nz, along y nx (ny-1) nz.
    let nc = nx * ny * (nz - 1) + (nx - 1) * ny * nz + nx * (ny - 1) * nz;
    assert_eq!(z.z, 2.0 * nc as f64 / (nx * ny * nz) as f64);
    assert_eq!(z.z_no_rattlers, Some(z.z));
}

#[test]
fn delaunay_volume_of_a_unit_cube_corners() {
    // 8 cube corners plus the centre: the hull is the cube, volume 1 to rounding.
    let mut pts: Vec<Point3<f64>> = (0..8)
        .map(|i| Point3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    pts.push(Point3::new(0.5, 0.5, 0.5));
    assert!((delaunay_volume(&pts).unwrap() - 1.0).abs() < 1e-12);
}
