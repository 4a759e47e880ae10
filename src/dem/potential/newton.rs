//! The minimax point of two convex potentials by Newton's method on its optimality
//! conditions, from a warm start (the contact's point and multiplier of the last step).
//!
//! Two strictly convex potentials meet at their minimax point with both constraints
//! active: `f_A(x) = f_B(x)` and `lambda grad f_A + (1 - lambda) grad f_B = 0`, `0 < lambda
//! < 1` (a potential is at least -1 everywhere, so the optimum of one alone cannot lie
//! below the other). Newton's method on these four equations converges quadratically from
//! a start this close: one or two iterations where the interior-point method, which must
//! shrink its barrier by a factor each iteration, takes ten. Where it does not converge
//! (a start too far off, a face switching on and off at each iterate) it says so, and the
//! caller falls back to the interior-point method.
//!
//! Its answer is the same optimum: the residuals end below 1e-10 (value) and 1e-9 (scaled
//! gradient), a point within about 1e-9 `L` of the optimum (the Newton system's matrix is
//! of order one in scaled units) and a value within 1e-10; the interior-point method stops
//! at a duality gap of 1e-12, a point within about `L sqrt(1e-12 / m)`, 1e-6 `L`.

use super::minimax::{Minimax, NotConverged, Potential, Start};
use super::shape::Eval;
use nalgebra::{Matrix3, Vector3};

/// `|f_A - f_B|` at the answer.
const VALUE_TOL: f64 = 1e-10;
/// `|lambda grad f_A + (1 - lambda) grad f_B|` at the answer, gradients in scaled units.
const GRADIENT_TOL: f64 = 1e-9;
const MAX_ITER: u32 = 8;
/// Halvings of a step before the method gives up.
const MAX_HALVINGS: u32 = 12;
/// The multiplier is kept this far inside (0, 1).
const LAMBDA_MARGIN: f64 = 1e-9;

/// The scaled state at one iterate: both potentials' values, gradients and Hessians times
/// `L^0`, `L`, `L^2`.
struct Iterate {
    xi: Vector3<f64>,
    lambda: f64,
    fa: Eval,
    fb: Eval,
}

impl Iterate {
    /// The residual's gradient part and value part.
    fn residual(&self) -> (Vector3<f64>, f64) {
        let l = self.lambda;
        (
            self.fa.grad * l + self.fb.grad * (1.0 - l),
            self.fa.f - self.fb.f,
        )
    }

    fn residual_norm(&self) -> f64 {
        let (g, v) = self.residual();
        (g.norm_squared() + v * v).sqrt()
    }

    fn converged(&self) -> bool {
        let (g, v) = self.residual();
        v.abs() <= VALUE_TOL && g.norm() <= GRADIENT_TOL
    }
}

/// Minimises `max(a, b)` from the warm `start` (whose multiplier must be given); `scale` is
/// the length `L` of the scaled coordinates `x = start.point + L xi`.
pub fn minimise_max_newton(
    a: &impl Potential,
    b: &impl Potential,
    start: Start,
    scale: f64,
) -> Result<Minimax, NotConverged> {
    let origin = start.point;
    let at = |xi: &Vector3<f64>| origin + xi * scale;
    let iterate = |xi: Vector3<f64>, lambda: f64| Iterate {
        xi,
        lambda,
        fa: scaled(a, &at(&xi), scale),
        fb: scaled(b, &at(&xi), scale),
    };
    let lambda0 = start.lambda_a.unwrap_or(0.5);
    let mut it = iterate(
        Vector3::zeros(),
        lambda0.clamp(LAMBDA_MARGIN, 1.0 - LAMBDA_MARGIN),
    );
    for n in 0..=MAX_ITER {
        if it.converged() {
            return Ok(Minimax {
                point: at(&it.xi),
                value: it.fa.f.max(it.fb.f),
                lambda_a: it.lambda,
                iterations: n,
            });
        }
        let step = (n < MAX_ITER).then(|| newton_step(&it)).flatten();
        let Some(next) = step.and_then(|(dx, dl)| line_search(&it, dx, dl, &iterate)) else {
            return Err(NotConverged {
                iterations: (n + 1).min(MAX_ITER),
                gap: (it.fa.f - it.fb.f).abs(),
                dual_residual: it.residual().0.norm(),
            });
        };
        it = next;
    }
    unreachable!("the last pass returns")
}

/// The largest step up to 1 along `(dx, dl)` keeping the multiplier inside (0, 1), halved
/// until the residual falls; `None` when no halving does.
fn line_search(
    it: &Iterate,
    dx: Vector3<f64>,
    dl: f64,
    iterate: &impl Fn(Vector3<f64>, f64) -> Iterate,
) -> Option<Iterate> {
    let mut s = 1.0f64;
    if dl > 0.0 {
        s = s.min((1.0 - LAMBDA_MARGIN - it.lambda) / dl);
    } else if dl < 0.0 {
        s = s.min((LAMBDA_MARGIN - it.lambda) / dl);
    }
    let norm = it.residual_norm();
    for _ in 0..MAX_HALVINGS {
        let trial = iterate(it.xi + dx * s, it.lambda + dl * s);
        if trial.residual_norm() < (1.0 - 1e-4 * s) * norm {
            return Some(trial);
        }
        s *= 0.5;
    }
    None
}

/// `p` at `x` in scaled units: gradient times `L`, Hessian times `L^2`.
#[inline]
fn scaled(p: &impl Potential, x: &Vector3<f64>, scale: f64) -> Eval {
    let e = p.eval(x);
    Eval {
        f: e.f,
        grad: e.grad * scale,
        hess: e.hess * (scale * scale),
    }
}

/// The Newton step `(dx, dlambda)` of the system `[H d; d^T 0] [dx; dl] = -[r; v]` with `H =
/// lambda H_A + (1 - lambda) H_B` (positive definite) and `d = grad f_A - grad f_B`, by
/// its Schur complement: `u = H^-1 d`, `w = H^-1 r`, `dl = (v - d.w) / d.u`, `dx = -(w + u
/// dl)`. `None` where `H` is not positive definite or `d` vanishes.
fn newton_step(it: &Iterate) -> Option<(Vector3<f64>, f64)> {
    let l = it.lambda;
    let h: Matrix3<f64> = it.fa.hess * l + it.fb.hess * (1.0 - l);
    let chol = h.cholesky()?;
    let d = it.fa.grad - it.fb.grad;
    let (r, v) = it.residual();
    let u = chol.solve(&d);
    let w = chol.solve(&r);
    let du = d.dot(&u);
    if !(du > 0.0 && du.is_finite()) {
        return None;
    }
    let dl = (v - d.dot(&w)) / du;
    let dx = -(w + u * dl);
    (dx.iter().all(|c| c.is_finite()) && dl.is_finite()).then_some((dx, dl))
}
