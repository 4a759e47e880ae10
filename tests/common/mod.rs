//! Synthetic states for the measurement tests (lattices, clumps, devices) and a thread-pool
//! helper for the thread-count invariance tests.
// Each test file uses a different part of this module.
#![allow(dead_code)]

use aor_campaign::measure::Snapshot;
use aor_campaign::measure::snapshot::{Body, Device, Sphere};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

pub const G: f64 = 9.81;
/// Member-sphere radius and centre distance of the study's tetra clump (docs/physics.md#the-grain).
pub const R_S: f64 = 3.101e-3;
pub const A_CLUMP: f64 = 1.899e-3;
pub const CLUMP_VOLUME: f64 = 3.3304e-7;
pub const D_CLUMP: f64 = 1e-2;

pub fn plane_strain() -> Device {
    Device::PlaneStrain {
        l_par: 0.10,
        w_par: 0.10,
        h_par: 0.19,
        ridge_height: 0.005,
    }
}

pub fn axisymmetric() -> Device {
    Device::Axisymmetric {
        r_cyl: 0.08,
        h_cyl: 0.09,
        rim_height: 0.01,
    }
}

pub fn snapshot(device: Device, bodies: Vec<Body>) -> Snapshot {
    Snapshot {
        device,
        gravity: Vector3::new(0.0, 0.0, -G),
        grain_diameter: D_CLUMP,
        bodies,
        contacts: Vec::new(),
    }
}

/// A single-sphere grain of density 1000.
pub fn sphere_body(id: usize, center: Point3<f64>, r: f64) -> Body {
    let volume = 4.0 / 3.0 * PI * r.powi(3);
    Body {
        id: id as u32,
        center,
        mass: 1000.0 * volume,
        volume,
        spheres: vec![Sphere { center, radius: r }],
    }
}

/// The study's tetra clump (density 1111) at `center`, rotated by `q`.
pub fn tetra_clump(id: usize, center: Point3<f64>, q: &UnitQuaternion<f64>) -> Body {
    let s2 = 2f64.sqrt();
    let s23 = (2.0f64 / 3.0).sqrt();
    let offsets = [
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(-s23, s2 / 3.0, -1.0 / 3.0),
        Vector3::new(0.0, -2.0 * s2 / 3.0, -1.0 / 3.0),
        Vector3::new(s23, s2 / 3.0, -1.0 / 3.0),
    ];
    Body {
        id: id as u32,
        center,
        mass: 1111.0 * CLUMP_VOLUME,
        volume: CLUMP_VOLUME,
        spheres: offsets
            .iter()
            .map(|o| Sphere {
                center: center + q * (o * A_CLUMP),
                radius: R_S,
            })
            .collect(),
    }
}

/// Simple cubic packing of touching spheres, `n^3` of them, centres at `2 r (i, j, k)`.
pub fn simple_cubic(n: usize, r: f64) -> Vec<Body> {
    let mut bodies = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = Point3::new(i as f64, j as f64, k as f64) * (2.0 * r);
                bodies.push(sphere_body(bodies.len(), c, r));
            }
        }
    }
    bodies
}

/// Face-centred cubic packing of touching spheres filling `m^3` cubic cells of side
/// `a = 2 sqrt(2) r` with corner `(0, 0, 0)`: every lattice point in `[0, m a]^3`.
pub fn face_centred_cubic(m: usize, r: f64) -> Vec<Body> {
    let a = 2.0 * 2f64.sqrt() * r;
    let mut bodies = Vec::new();
    // Lattice points are (i, j, k) a/2 with i + j + k even.
    for i in 0..=2 * m {
        for j in 0..=2 * m {
            for k in 0..=2 * m {
                if (i + j + k) % 2 == 0 {
                    let c = Point3::new(i as f64, j as f64, k as f64) * (a / 2.0);
                    bodies.push(sphere_body(bodies.len(), c, r));
                }
            }
        }
    }
    bodies
}

/// Two member spheres of different clumps overlap?
fn clumps_overlap(a: &Body, b: &Body) -> bool {
    a.spheres.iter().any(|s| {
        b.spheres
            .iter()
            .any(|t| (s.center - t.center).norm() < s.radius + t.radius)
    })
}

/// A packed box sample of tetra clumps: sites of a jittered face-centred cubic lattice with
/// nearest-neighbour distance `spacing`, each clump in a random orientation, redrawn up to
/// 50 times while it overlaps a neighbour (the site stays empty if none fits). `cells`
/// cubic cells along each axis, corner at `(d, d, 0) + spacing/2`.
pub fn packed_clumps(cells: usize, spacing: f64, seed: u64) -> Vec<Body> {
    let a = spacing * 2f64.sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bodies: Vec<Body> = Vec::new();
    for i in 0..2 * cells {
        for j in 0..2 * cells {
            for k in 0..2 * cells {
                if (i + j + k) % 2 != 0 {
                    continue;
                }
                let site = Point3::new(i as f64, j as f64, k as f64) * (a / 2.0)
                    + Vector3::repeat(spacing / 2.0);
                for _ in 0..50 {
                    let jitter = Vector3::from_fn(|_, _| rng.random_range(-0.03..0.03) * spacing);
                    let q = UnitQuaternion::from_scaled_axis(Vector3::from_fn(|_, _| {
                        rng.random_range(-PI..PI)
                    }));
                    let clump = tetra_clump(bodies.len(), site + jitter, &q);
                    let blocked = bodies.iter().any(|b| {
                        (b.center - clump.center).norm() < 2.0 * D_CLUMP
                            && clumps_overlap(b, &clump)
                    });
                    if !blocked {
                        bodies.push(clump);
                        break;
                    }
                }
            }
        }
    }
    bodies
}

/// Runs `f` on a rayon pool of `threads` threads (the thread-count invariance tests), every
/// loop of its steps split down to single items: a small scene's would not split at all in
/// sized pieces, and the test could not fail.
pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    aor_campaign::dem::split::finest_on(threads, f).unwrap()
}
