//! Outer-surface detection (docs/physics.md#outer-surface) and the projection onto the
//! vertical plane of the AOR fits (docs/physics.md#angle-of-repose).

use super::snapshot::{Device, Snapshot};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One point of the outer surface: a member-sphere centre, kept as the outermost of its cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfacePoint {
    /// Index into `Snapshot::bodies` of the grain the sphere belongs to.
    pub body: usize,
    pub position: Point3<f64>,
    /// Horizontal distance from the open side (ridge or rim).
    pub x_tilde: f64,
    /// Height, `z`.
    pub y_tilde: f64,
}

/// `x~_box`: the container's extent along `x~` (`L_par` or `R_cyl`).
pub fn x_tilde_box(device: &Device) -> f64 {
    match device {
        Device::PlaneStrain { l_par, .. } => *l_par,
        Device::Axisymmetric { r_cyl, .. } => *r_cyl,
    }
}

/// `x~` of a world point: distance from the ridge plane `x = L_par`, or `R_cyl - r`.
pub fn x_tilde(device: &Device, p: &Point3<f64>) -> f64 {
    match device {
        Device::PlaneStrain { l_par, .. } => l_par - p.x,
        Device::Axisymmetric { r_cyl, .. } => r_cyl - p.x.hypot(p.y),
    }
}

/// `N = round(L / d_clump) - 1` intervals along a coordinate of length `L` (at least one).
pub fn interval_count(length: f64, grain_diameter: f64) -> usize {
    let n = (length / grain_diameter).round() - 1.0;
    if n >= 1.0 { n as usize } else { 1 }
}

/// A 2D grid of `n_u x n_v` cells over `[0, len_u) x [0, len_v)` keeping the candidate of
/// largest key in each cell.
struct OutermostGrid {
    n_u: usize,
    n_v: usize,
    len_u: f64,
    len_v: f64,
    best: Vec<Option<(f64, usize, usize)>>,
}

impl OutermostGrid {
    fn new(len_u: f64, len_v: f64, d: f64) -> Self {
        let (n_u, n_v) = (interval_count(len_u, d), interval_count(len_v, d));
        Self {
            n_u,
            n_v,
            len_u,
            len_v,
            best: vec![None; n_u * n_v],
        }
    }

    fn cell(coord: f64, len: f64, n: usize) -> Option<usize> {
        // Interval i spans [i L/N, (i+1) L/N); points outside [0, L) are in no cell.
        if !(0.0..len).contains(&coord) {
            return None;
        }
        Some(((coord / len * n as f64) as usize).min(n - 1))
    }

    fn offer(&mut self, u: f64, v: f64, key: f64, body: usize, sphere: usize) {
        let (Some(i), Some(j)) = (
            Self::cell(u, self.len_u, self.n_u),
            Self::cell(v, self.len_v, self.n_v),
        ) else {
            return;
        };
        let slot = &mut self.best[i * self.n_v + j];
        if slot.is_none_or(|(k, _, _)| key > k) {
            *slot = Some((key, body, sphere));
        }
    }
}

/// The outer surface of a state: in each cell, the outermost member-sphere centre (largest
/// `z` over an `(x, y)` grid in plane strain; largest `r` over a `(theta, z)` grid in the
/// axisymmetric device). Points come in cell order.
///
/// With grains of several sizes a centre lies a sphere's radius under its top, and a heap
/// that sorts its sizes along the slope would tilt a line through centres: each sphere
/// then counts by its top less the largest radius of the state (its centre moved outward
/// by `r - r_max`), which is the centre itself for spheres of the largest radius.
pub fn outer_surface(snapshot: &Snapshot) -> Vec<SurfacePoint> {
    let d = snapshot.grain_diameter;
    let mixed = snapshot
        .bodies
        .iter()
        .any(|b| b.volume != snapshot.bodies[0].volume);
    let r_max = snapshot
        .bodies
        .iter()
        .flat_map(|b| &b.spheres)
        .map(|s| s.radius)
        .fold(0.0, f64::max);
    let lift = |radius: f64| if mixed { radius - r_max } else { 0.0 };
    let mut grid = match &snapshot.device {
        Device::PlaneStrain { l_par, w_par, .. } => OutermostGrid::new(*l_par, *w_par, d),
        Device::Axisymmetric { r_cyl, h_cyl, .. } => {
            OutermostGrid::new(2.0 * PI * r_cyl, *h_cyl, d)
        }
    };
    for (b, body) in snapshot.bodies.iter().enumerate() {
        for (s, sphere) in body.spheres.iter().enumerate() {
            let c = &sphere.center;
            let lift = lift(sphere.radius);
            match &snapshot.device {
                Device::PlaneStrain { .. } => grid.offer(c.x, c.y, c.z + lift, b, s),
                Device::Axisymmetric { r_cyl, .. } => {
                    let theta = c.y.atan2(c.x).rem_euclid(2.0 * PI);
                    grid.offer(r_cyl * theta, c.z, c.x.hypot(c.y) + lift, b, s);
                }
            }
        }
    }
    grid.best
        .iter()
        .flatten()
        .map(|&(_, b, s)| {
            let sphere = &snapshot.bodies[b].spheres[s];
            let position = outward(&snapshot.device, sphere.center, lift(sphere.radius));
            SurfacePoint {
                body: b,
                position,
                x_tilde: x_tilde(&snapshot.device, &position),
                y_tilde: position.z,
            }
        })
        .collect()
}

/// `c` moved `by` outward: up in plane strain, away from the axis in the axisymmetric
/// device (`c` itself when `by` is 0).
fn outward(device: &Device, c: Point3<f64>, by: f64) -> Point3<f64> {
    if by == 0.0 {
        return c;
    }
    match device {
        Device::PlaneStrain { .. } => Point3::new(c.x, c.y, c.z + by),
        Device::Axisymmetric { .. } => {
            let rho = c.x.hypot(c.y);
            let f = if rho > 0.0 { (rho + by) / rho } else { 1.0 };
            Point3::new(c.x * f, c.y * f, c.z)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_count_follows_the_study() {
        // L_par = 0.10 m, d = 0.01 m: round(10) - 1 = 9 intervals.
        assert_eq!(interval_count(0.10, 0.01), 9);
        // L_theta = 2 pi 0.08 m = 0.5027 m: round(50.27) - 1 = 49.
        assert_eq!(interval_count(2.0 * PI * 0.08, 0.01), 49);
    }

    /// A slope of single spheres at 30 degrees, their tops on the line, large spheres at the
    /// toe and small ones up the slope (a heap that sorted its sizes): the surface points lie
    /// on the tops' line less the largest radius, so the slope is the tops', where the
    /// centres alone would tilt it.
    #[test]
    fn mixed_sizes_count_by_their_tops() {
        use crate::measure::snapshot::{Body, Sphere};
        let (l, w) = (0.1, 0.01);
        let slope = 30f64.to_radians().tan();
        let mut bodies = Vec::new();
        for i in 0..9 {
            let x = l * (i as f64 + 0.5) / 9.0;
            let r = if x > l / 2.0 { 0.004 } else { 0.002 };
            let top = 0.01 + (l - x) * slope;
            let c = Point3::new(x, w / 2.0, top - r);
            bodies.push(Body {
                id: i,
                center: c,
                mass: r.powi(3),
                volume: r.powi(3),
                spheres: vec![Sphere {
                    center: c,
                    radius: r,
                }],
            });
        }
        let snap = Snapshot {
            device: Device::PlaneStrain {
                l_par: l,
                w_par: w,
                h_par: 0.2,
                ridge_height: 0.005,
            },
            gravity: nalgebra::Vector3::new(0.0, 0.0, -9.81),
            grain_diameter: l / 10.0,
            bodies,
            contacts: Vec::new(),
        };
        let points = outer_surface(&snap);
        assert_eq!(points.len(), 9);
        for p in &points {
            let want = 0.01 + p.x_tilde * slope - 0.004;
            assert!((p.y_tilde - want).abs() < 1e-15, "{} {want}", p.y_tilde);
        }
        // One size: the centres themselves.
        let mut one = snap.clone();
        for b in &mut one.bodies {
            b.volume = 1.0;
        }
        for p in outer_surface(&one) {
            assert_eq!(p.position, one.bodies[p.body].spheres[0].center);
        }
    }

    #[test]
    fn cells_are_half_open() {
        assert_eq!(OutermostGrid::cell(0.0, 1.0, 4), Some(0));
        assert_eq!(OutermostGrid::cell(0.25, 1.0, 4), Some(1));
        assert_eq!(OutermostGrid::cell(1.0, 1.0, 4), None);
        assert_eq!(OutermostGrid::cell(-1e-9, 1.0, 4), None);
    }
}
