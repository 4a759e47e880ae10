//! Mass properties of a potential particle by converged integration of `f <= 0`.
//!
//! The particle is convex and holds its origin, so it is star-shaped about it: along each
//! direction `u` the surface is at one distance `rho(u)` (a bracketed root). Volume and
//! moments then follow from exact radial integrals (`rho^3/3`, `rho^4/4 u`, `rho^5/5 u u^T`)
//! and the area from `rho^2 / (n . u)`, `n` the outward normal, over a product quadrature
//! on the sphere (Gauss–Legendre in `cos(theta)`, uniform in `phi`). The grid is doubled
//! until volume, inertia and area change by less than 1e-6 (relative) between two grids.

use super::shape::PotentialShape;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::f64::consts::PI;

/// Mass properties per unit density and shape descriptors.
#[derive(Clone, Debug, Serialize)]
pub struct PotentialMass {
    pub volume: f64,
    /// Centre of mass in the particle frame.
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor per unit density about the centre of mass, m^5.
    pub inertia_per_density: Matrix3<f64>,
    pub surface_area: f64,
    /// Area of the equal-volume sphere over the area.
    pub sphericity: f64,
    /// Largest distance from the origin to the surface (the bounding sphere).
    pub bounding_radius: f64,
    /// Polar nodes of the final grid (azimuthal: twice as many).
    pub grid: usize,
    /// Relative change of the volume between the last two grids.
    pub volume_change: f64,
}

const TOLERANCE: f64 = 1e-6;
const MAX_GRID: usize = 512;

impl PotentialMass {
    pub fn of(shape: &PotentialShape) -> Self {
        let mut n = 32;
        let mut prev = Self::on_grid(shape, n);
        loop {
            n *= 2;
            let next = Self::on_grid(shape, n);
            let dv = rel(next.volume, prev.volume);
            let di = (next.inertia_per_density - prev.inertia_per_density).norm()
                / next.inertia_per_density.norm();
            let da = rel(next.surface_area, prev.surface_area);
            if (dv < TOLERANCE && di < TOLERANCE && da < TOLERANCE) || n >= MAX_GRID {
                return Self {
                    volume_change: dv,
                    ..next
                };
            }
            prev = next;
        }
    }

    fn on_grid(shape: &PotentialShape, n: usize) -> Self {
        let (mu, w_mu) = gauss_legendre(n);
        let n_phi = 2 * n;
        let d_phi = 2.0 * PI / n_phi as f64;
        let (mut v, mut m1, mut m2, mut area, mut r_max) =
            (0.0, Vector3::zeros(), Matrix3::zeros(), 0.0, 0.0f64);
        for (&c, &wc) in mu.iter().zip(&w_mu) {
            let s = (1.0 - c * c).sqrt();
            for j in 0..n_phi {
                let phi = (j as f64 + 0.5) * d_phi;
                let u = Vector3::new(s * phi.cos(), s * phi.sin(), c);
                let rho = shape.ray_distance(&u);
                let w = wc * d_phi;
                let normal = shape.eval(&(u * rho)).grad.normalize();
                v += w * rho.powi(3) / 3.0;
                m1 += u * (w * rho.powi(4) / 4.0);
                m2 += u * u.transpose() * (w * rho.powi(5) / 5.0);
                area += w * rho * rho / normal.dot(&u);
                r_max = r_max.max(rho);
            }
        }
        let com = m1 / v;
        let second = m2 - com * com.transpose() * v;
        let inertia = Matrix3::identity() * second.trace() - second;
        let sphericity = PI.cbrt() * (6.0 * v).powf(2.0 / 3.0) / area;
        Self {
            volume: v,
            center_of_mass: com,
            inertia_per_density: inertia,
            surface_area: area,
            sphericity,
            // The grid's largest ray may miss the farthest point by about
            // `rho (1 - cos(h))`, `h` the node spacing: widen by that bound.
            bounding_radius: r_max * (1.0 + (PI / n as f64).powi(2)),
            grid: n,
            volume_change: f64::NAN,
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs()
}

/// Gauss–Legendre nodes and weights on `[-1, 1]` (Newton's method on the Legendre polynomial `P_n`).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}
