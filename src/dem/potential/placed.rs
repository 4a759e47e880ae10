//! A posed potential particle with its faces turned into the world once, for the many
//! evaluations of one contact's solve: `f`, its gradient and Hessian straight in world
//! coordinates (no rotation of the point, the gradient and the Hessian at every
//! evaluation), and the chord's end along a ray exactly.

use super::minimax::Potential;
use super::shape::{Eval, Posed, PotentialShape};
use nalgebra::{Matrix3, Vector3};

/// Faces a placed particle holds; a shape with more is evaluated through [`Posed`].
pub const MAX_FACES: usize = 20;

/// One face in world coordinates: outward normal and its offset, `n . x - d`.
#[derive(Clone, Copy, Debug, Default)]
struct Face {
    normal: Vector3<f64>,
    offset: f64,
}

/// `f_world(x) = (1 - k) / r^2 sum <n_i . x - d_i>^2 + k / R^2 |x - c|^2 - 1`.
#[derive(Clone, Copy, Debug)]
pub struct Placed<'a> {
    pub shape: &'a PotentialShape,
    pub center: Vector3<f64>,
    faces: [Face; MAX_FACES],
    n_faces: usize,
    /// `(1 - k) / r^2` and `k / R^2`.
    w: f64,
    c: f64,
}

impl<'a> Placed<'a> {
    /// `None` for a shape of more than [`MAX_FACES`] faces.
    pub fn of(p: &Posed<'a>) -> Option<Self> {
        let shape = p.shape;
        if shape.planes.len() > MAX_FACES {
            return None;
        }
        let rot = p.orientation.to_rotation_matrix();
        let mut faces = [Face::default(); MAX_FACES];
        for (f, plane) in faces.iter_mut().zip(&shape.planes) {
            let normal = rot * plane.normal;
            *f = Face {
                normal,
                offset: plane.distance + normal.dot(&p.center),
            };
        }
        Some(Self {
            shape,
            center: p.center,
            faces,
            n_faces: shape.planes.len(),
            w: (1.0 - shape.k) / (shape.r * shape.r),
            c: shape.k / (shape.big_r * shape.big_r),
        })
    }

    fn faces(&self) -> &[Face] {
        &self.faces[..self.n_faces]
    }

    /// The distance from `x` (inside) to the surface along the unit `dir`: the larger root
    /// of the piece of the convex piecewise quadratic `f(x + s dir)` where it changes sign
    /// (as [`PotentialShape::ray_exit`], in world coordinates).
    pub fn ray_exit(&self, x: &Vector3<f64>, dir: &Vector3<f64>) -> f64 {
        let mut ends = [f64::INFINITY; MAX_FACES + 1];
        let mut n_ends = 0;
        for f in self.faces() {
            let t = -(f.normal.dot(x) - f.offset) / f.normal.dot(dir);
            if t > 0.0 && t.is_finite() {
                ends[n_ends] = t;
                n_ends += 1;
            }
        }
        let ends = &mut ends[..=n_ends];
        ends.sort_unstable_by(f64::total_cmp);
        let mut lo = 0.0;
        for &hi in ends.iter() {
            let mid = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                lo + 1.0
            };
            let at = x + dir * lo;
            let rel = at - self.center;
            let (mut q2, mut q1, mut q0) = (
                self.c * dir.norm_squared(),
                2.0 * self.c * rel.dot(dir),
                self.c * rel.norm_squared() - 1.0,
            );
            for f in self.faces() {
                if f.normal.dot(&(x + dir * mid)) - f.offset > 0.0 {
                    let (a, b) = (f.normal.dot(&at) - f.offset, f.normal.dot(dir));
                    q2 += self.w * b * b;
                    q1 += 2.0 * self.w * a * b;
                    q0 += self.w * a * a;
                }
            }
            if let Some(sigma) = larger_root(q2, q1, q0)
                && lo + sigma <= hi
            {
                return lo + sigma;
            }
            lo = hi;
        }
        lo
    }
}

/// The positive root of `q2 s^2 + q1 s + q0` (`q2 > 0`, `q0 < 0` up to rounding), in the
/// form free of cancellation.
pub fn larger_root(q2: f64, q1: f64, q0: f64) -> Option<f64> {
    let disc = (q1 * q1 - 4.0 * q2 * q0).max(0.0).sqrt();
    let s = if q1 >= 0.0 {
        -2.0 * q0 / (q1 + disc)
    } else {
        (disc - q1) / (2.0 * q2)
    };
    s.is_finite().then_some(s)
}

impl Potential for Placed<'_> {
    #[inline]
    fn eval(&self, x: &Vector3<f64>) -> Eval {
        let rel = x - self.center;
        let mut planes = 0.0;
        let mut grad = rel * (2.0 * self.c);
        let mut hess = Matrix3::from_diagonal_element(2.0 * self.c);
        for f in self.faces() {
            let s = f.normal.dot(x) - f.offset;
            if s > 0.0 {
                planes += s * s;
                grad += f.normal * (2.0 * self.w * s);
                hess += f.normal * f.normal.transpose() * (2.0 * self.w);
            }
        }
        Eval {
            f: self.w * planes + self.c * rel.norm_squared() - 1.0,
            grad,
            hess,
        }
    }

    #[inline]
    fn value(&self, x: &Vector3<f64>) -> f64 {
        let mut planes = 0.0;
        for f in self.faces() {
            let s = f.normal.dot(x) - f.offset;
            if s > 0.0 {
                planes += s * s;
            }
        }
        self.w * planes + self.c * (x - self.center).norm_squared() - 1.0
    }
}
