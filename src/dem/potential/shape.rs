//! The potential function (docs/physics.md#the-potential-particle), its gradient and
//! Hessian, in particle coordinates:
//!
//! `f(x) = (1 - k) (sum_i <n_i . x - d_i>^2 / r^2 - 1) + k (|x|^2 / R^2 - 1)`.
//!
//! `f` is convex and, for `k > 0`, strongly convex (its Hessian is at least `2k/R^2 I`),
//! which is what makes the contact problem well posed.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;

/// One face plane: outward unit normal and distance from the particle's origin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plane {
    pub normal: Vector3<f64>,
    pub distance: f64,
}

/// A potential particle's shape (no pose).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PotentialShape {
    pub name: String,
    pub planes: Vec<Plane>,
    /// Rounding radius `r`, m.
    pub r: f64,
    /// Shadow-sphere radius `R`, m.
    pub big_r: f64,
    /// Weight of the shadow sphere, `0 < k <= 1`.
    pub k: f64,
}

/// `f`, its gradient and Hessian at one point.
#[derive(Clone, Copy, Debug)]
pub struct Eval {
    pub f: f64,
    pub grad: Vector3<f64>,
    pub hess: Matrix3<f64>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PotentialError {
    #[error("k must lie in (0, 1], got {0}")]
    BadK(f64),
    #[error("r and R must be positive and finite, got r = {r}, R = {big_r}")]
    BadRadius { r: f64, big_r: f64 },
    #[error("plane {0}: the normal must be a finite non-zero vector")]
    BadPlane(usize),
    #[error("the origin must lie inside the particle (f(0) = {0} >= 0)")]
    OriginOutside(f64),
    #[error("unknown potential shape `{0}` (known: jgs-tetra-pp)")]
    Unknown(String),
}

/// Face distance of the study's grain: a third of the 1.899e-3 m vertex distance.
pub const JGS_PP_FACE_DISTANCE: f64 = 6.3299e-4;
/// Weight of the shadow sphere of the study's grain.
pub const JGS_PP_K: f64 = 0.65;

impl PotentialShape {
    /// A shape from planes (normals are normalised) and `r`, `R`, `k`.
    pub fn new(
        name: &str,
        planes: &[(Vector3<f64>, f64)],
        r: f64,
        big_r: f64,
        k: f64,
    ) -> Result<Self, PotentialError> {
        if !(k > 0.0 && k <= 1.0) {
            return Err(PotentialError::BadK(k));
        }
        if !(r.is_finite() && r > 0.0 && big_r.is_finite() && big_r > 0.0) {
            return Err(PotentialError::BadRadius { r, big_r });
        }
        let mut out = Vec::with_capacity(planes.len());
        for (i, (n, d)) in planes.iter().enumerate() {
            let len = n.norm();
            if !(len.is_finite() && len > 0.0 && d.is_finite()) {
                return Err(PotentialError::BadPlane(i));
            }
            out.push(Plane {
                normal: n / len,
                distance: *d,
            });
        }
        let shape = Self {
            name: name.into(),
            planes: out,
            r,
            big_r,
            k,
        };
        let f0 = shape.value(&Vector3::zeros());
        if f0 >= 0.0 {
            return Err(PotentialError::OriginOutside(f0));
        }
        Ok(shape)
    }

    /// The study's grain `jgs-tetra-pp` (docs/physics.md#the-potential-particle): the faces
    /// of the tetrahedron on the clump's sphere centres, `r = r_s`, `R = sqrt(2) r_s`,
    /// `k = 0.65`.
    pub fn jgs_tetra_pp() -> Self {
        let r_s = crate::dem::shape::JGS_SPHERE_RADIUS;
        // Each face is opposite one clump sphere centre: its outward normal is minus that
        // centre's direction, so the four centres are the tetrahedron's vertices.
        let planes: Vec<_> = crate::dem::shape::jgs_tetra_directions()
            .iter()
            .map(|v| (-v, JGS_PP_FACE_DISTANCE))
            .collect();
        Self::new("jgs-tetra-pp", &planes, r_s, 2f64.sqrt() * r_s, JGS_PP_K)
            .expect("the study's grain is valid")
    }

    /// A potential shape by name.
    pub fn named(name: &str) -> Result<Self, PotentialError> {
        match name {
            "jgs-tetra-pp" => Ok(Self::jgs_tetra_pp()),
            _ => Err(PotentialError::Unknown(name.into())),
        }
    }

    /// `f` only (the cheap path of line searches).
    #[inline]
    pub fn value(&self, x: &Vector3<f64>) -> f64 {
        let mut planes = 0.0;
        for p in &self.planes {
            let s = p.normal.dot(x) - p.distance;
            if s > 0.0 {
                planes += s * s;
            }
        }
        let inv_r2 = 1.0 / (self.r * self.r);
        let inv_big_r2 = 1.0 / (self.big_r * self.big_r);
        (1.0 - self.k) * (planes * inv_r2 - 1.0) + self.k * (x.norm_squared() * inv_big_r2 - 1.0)
    }

    /// `f`, gradient and Hessian.
    #[inline]
    pub fn eval(&self, x: &Vector3<f64>) -> Eval {
        let inv_r2 = 1.0 / (self.r * self.r);
        let inv_big_r2 = 1.0 / (self.big_r * self.big_r);
        let w = 1.0 - self.k;
        let mut planes = 0.0;
        let mut grad = x * (2.0 * self.k * inv_big_r2);
        let mut hess = Matrix3::identity() * (2.0 * self.k * inv_big_r2);
        for p in &self.planes {
            let s = p.normal.dot(x) - p.distance;
            if s > 0.0 {
                planes += s * s;
                grad += p.normal * (2.0 * w * s * inv_r2);
                hess += p.normal * p.normal.transpose() * (2.0 * w * inv_r2);
            }
        }
        Eval {
            f: w * (planes * inv_r2 - 1.0) + self.k * (x.norm_squared() * inv_big_r2 - 1.0),
            grad,
            hess,
        }
    }

    /// The smallest curvature of `f` (strong-convexity modulus), 1/m^2.
    pub fn convexity_modulus(&self) -> f64 {
        2.0 * self.k / (self.big_r * self.big_r)
    }

    /// Distance from the origin to the surface along the unit direction `u`: the root of the
    /// convex `t -> f(t u)`, which is negative at 0, found by bracketing and safeguarded
    /// Newton steps (bisection whenever Newton would leave the bracket).
    pub fn ray_distance(&self, u: &Vector3<f64>) -> f64 {
        let g = |t: f64| self.value(&(u * t));
        let (mut lo, mut hi) = (0.0, self.big_r);
        while g(hi) < 0.0 {
            lo = hi;
            hi *= 2.0;
        }
        bracketed_root(
            |t| {
                let e = self.eval(&(u * t));
                (e.f, e.grad.dot(u))
            },
            lo,
            hi,
        )
    }
}

/// Root of `g` in `[lo, hi]` with `g(lo) < 0 <= g(hi)`; `g` returns value and derivative.
/// Newton steps inside the bracket, bisection otherwise; stops at a 1e-14 relative bracket.
pub fn bracketed_root(g: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64) -> f64 {
    let mut t = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (v, d) = g(t);
        if v < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t - v / d;
        let next = if newton > lo && newton < hi && newton.is_finite() {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-14 * (lo.abs() + hi.abs()) || hi - lo <= 1e-15 * hi.abs() {
            return next;
        }
        t = next;
    }
    t
}

/// A shape placed in the world: `f_world(x) = f(q^-1 (x - c))`.
#[derive(Clone, Copy, Debug)]
pub struct Posed<'a> {
    pub shape: &'a PotentialShape,
    pub center: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
}

impl Posed<'_> {
    #[inline]
    pub fn local(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.orientation
            .inverse_transform_vector(&(x - self.center))
    }

    #[inline]
    pub fn value(&self, x: &Vector3<f64>) -> f64 {
        self.shape.value(&self.local(x))
    }

    /// `f`, gradient and Hessian in world coordinates.
    #[inline]
    pub fn eval(&self, x: &Vector3<f64>) -> Eval {
        let e = self.shape.eval(&self.local(x));
        let rot = self.orientation.to_rotation_matrix();
        let m = rot.matrix();
        Eval {
            f: e.f,
            grad: m * e.grad,
            hess: m * e.hess * m.transpose(),
        }
    }
}
