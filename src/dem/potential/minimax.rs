//! The contact point of two convex potentials: the `x` that minimises `max(f_A(x), f_B(x))`,
//! written as `min t` subject to `f_A(x) <= t`, `f_B(x) <= t`, and solved by a primal-dual
//! interior-point method (Boyd & Vandenberghe, §11.7) with a backtracking line search on the
//! residual norm. The optimum `t*` is negative exactly when the two regions overlap.
//!
//! The problem is posed in scaled coordinates `x = origin + L xi` so that `f` values, `xi`
//! and the Newton system are all of order one whatever the particle size.

use super::shape::Eval;
use nalgebra::{SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// How a warm-started contact is solved (docs/physics.md#potential-particle-contact).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// Newton's method on the optimality conditions from the warm start, the interior-point
    /// method for a cold start and whenever Newton fails; the chord's ends exactly.
    #[default]
    Newton,
    /// The interior-point method for every solve, the chord's ends by bracketed roots.
    InteriorPoint,
}

impl Solver {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// A convex function of a world point: value, gradient and Hessian.
pub trait Potential {
    fn eval(&self, x: &Vector3<f64>) -> Eval;
    fn value(&self, x: &Vector3<f64>) -> f64;
}

impl Potential for super::shape::Posed<'_> {
    fn eval(&self, x: &Vector3<f64>) -> Eval {
        super::shape::Posed::eval(self, x)
    }
    fn value(&self, x: &Vector3<f64>) -> f64 {
        super::shape::Posed::value(self, x)
    }
}

/// The optimum and how it was reached.
#[derive(Clone, Copy, Debug)]
pub struct Minimax {
    pub point: Vector3<f64>,
    /// `max(f_A, f_B)` at `point` (`t*`).
    pub value: f64,
    /// Multiplier of `f_A`'s constraint (that of `f_B` is `1 - lambda_a` at the optimum).
    pub lambda_a: f64,
    pub iterations: u32,
}

/// The solver did not meet its tolerances: counted and handled by the caller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotConverged {
    pub iterations: u32,
    pub gap: f64,
    pub dual_residual: f64,
}

/// Start of the iteration: a point and (for a warm start) the previous multiplier.
#[derive(Clone, Copy, Debug)]
pub struct Start {
    pub point: Vector3<f64>,
    pub lambda_a: Option<f64>,
}

/// Tolerances: surrogate duality gap (f units, so `|x - x*| <~ L sqrt(gap / m)` for a
/// strong-convexity modulus `m` in scaled units) and dual residual.
const GAP_TOL: f64 = 1e-12;
const DUAL_TOL: f64 = 1e-10;
const MAX_ITER: u32 = 100;
/// Barrier parameter growth per iteration (Boyd's `mu`).
const MU: f64 = 10.0;

/// Minimises `max(a, b)` from `start`; `scale` is the length `L` of the scaled coordinates.
///
/// A solve that fails is started once more where it stopped, as a warm start. Some poses
/// (grains barely touching, one constraint's linearisation far off its curvature) drive the
/// iterate against one constraint's boundary, off the central path: every later Newton step
/// is cut to a few thousandths to stay feasible, and 100 iterations bring the gap only from
/// 1e-5 to 1e-5. The restart gives both constraints the same slack again and converges.
/// A solve that converges the first time is not touched (the same bits as without it).
pub fn minimise_max(
    a: &impl Potential,
    b: &impl Potential,
    start: Start,
    scale: f64,
) -> Result<Minimax, NotConverged> {
    let (first, stopped) = match solve(a, b, start, scale) {
        Ok(m) => return Ok(m),
        Err(e) => e,
    };
    let spent = first.iterations + 1;
    match solve(a, b, stopped, scale) {
        Ok(m) => Ok(Minimax {
            iterations: m.iterations + spent,
            ..m
        }),
        Err((e, _)) => Err(NotConverged {
            iterations: e.iterations + spent,
            ..e
        }),
    }
}

/// Minimises `max(a, b)` by `solver`: Newton's method from a warm start, the interior-point
/// method from the same start where Newton fails (its iterations counted in); the
/// interior-point method for a cold start or with [`Solver::InteriorPoint`].
pub fn minimise_max_by(
    solver: Solver,
    a: &impl Potential,
    b: &impl Potential,
    start: Start,
    scale: f64,
) -> Result<Minimax, NotConverged> {
    if solver != Solver::Newton || start.lambda_a.is_none() {
        return minimise_max(a, b, start, scale);
    }
    let spent = match super::newton::minimise_max_newton(a, b, start, scale) {
        Ok(m) => return Ok(m),
        Err(e) => e.iterations,
    };
    match minimise_max(a, b, start, scale) {
        Ok(m) => Ok(Minimax {
            iterations: m.iterations + spent,
            ..m
        }),
        Err(e) => Err(NotConverged {
            iterations: e.iterations + spent,
            ..e
        }),
    }
}

/// One run of the interior-point iteration; a failure comes with where it stopped.
fn solve(
    a: &impl Potential,
    b: &impl Potential,
    start: Start,
    scale: f64,
) -> Result<Minimax, (NotConverged, Start)> {
    let origin = start.point;
    let at = |xi: &Vector3<f64>| origin + xi * scale;
    // Scaled evaluations: gradient times L, Hessian times L^2.
    let eval = |p: &dyn Fn(&Vector3<f64>) -> Eval, xi: &Vector3<f64>| {
        let e = p(&at(xi));
        Eval {
            f: e.f,
            grad: e.grad * scale,
            hess: e.hess * (scale * scale),
        }
    };
    // Where a failed run stopped, for the restart.
    let stopped = |xi: &Vector3<f64>, lam: &[f64; 2]| Start {
        point: at(xi),
        lambda_a: Some(lam[0]),
    };
    let ea = |xi: &Vector3<f64>| eval(&|x| a.eval(x), xi);
    let eb = |xi: &Vector3<f64>| eval(&|x| b.eval(x), xi);

    let mut xi = Vector3::zeros();
    let (mut fa, mut fb) = (ea(&xi), eb(&xi));
    let warm = start.lambda_a.is_some();
    // Strictly feasible start: a small slack on a warm start (near the old optimum), a
    // generous one cold.
    let slack = if warm { 1e-3 } else { 1.0 };
    let mut t = fa.f.max(fb.f) + slack;
    let la0 = start.lambda_a.unwrap_or(0.5).clamp(0.05, 0.95);
    let mut lam = [la0, 1.0 - la0];
    let mut last = NotConverged {
        iterations: 0,
        gap: f64::INFINITY,
        dual_residual: f64::INFINITY,
    };
    for it in 0..MAX_ITER {
        let g = [fa.f - t, fb.f - t];
        let gap = -(g[0] * lam[0] + g[1] * lam[1]);
        let tau = MU * 2.0 / gap;
        let r = residual(&fa, &fb, &lam, &g, tau);
        let dual = r.fixed_rows::<4>(0).norm();
        last = NotConverged {
            iterations: it,
            gap,
            dual_residual: dual,
        };
        if gap <= GAP_TOL && dual <= DUAL_TOL {
            return Ok(Minimax {
                point: at(&xi),
                value: fa.f.max(fb.f),
                lambda_a: lam[0],
                iterations: it,
            });
        }
        let Some(step) = newton_matrix(&fa, &fb, &lam, &g).lu().solve(&(-r)) else {
            return Err((last, stopped(&xi, &lam)));
        };
        let (dx, dt) = (step.fixed_rows::<3>(0).into_owned(), step[3]);
        let dl = [step[4], step[5]];
        // Largest step keeping lambda > 0, then backtrack to strict feasibility and a
        // sufficient decrease of the residual.
        let s = 0.99 * positive_step(&lam, &dl);
        let r_norm = r.norm();
        let trial = |s: f64| {
            let xi_n = xi + dx * s;
            let t_n = t + dt * s;
            let (fa_n, fb_n) = (ea(&xi_n), eb(&xi_n));
            let g_n = [fa_n.f - t_n, fb_n.f - t_n];
            if !(g_n[0] < 0.0 && g_n[1] < 0.0) {
                return None;
            }
            let lam_n = [lam[0] + dl[0] * s, lam[1] + dl[1] * s];
            let r_n = residual(&fa_n, &fb_n, &lam_n, &g_n, tau);
            (r_n.norm() <= (1.0 - 0.01 * s) * r_norm).then_some((xi_n, t_n, fa_n, fb_n, lam_n))
        };
        let Some(next) = backtrack(s, trial) else {
            return Err((last, stopped(&xi, &lam)));
        };
        (xi, t, fa, fb, lam) = next;
    }
    Err((last, stopped(&xi, &lam)))
}

/// The Newton system's matrix in `(dx, dt, dlambda_a, dlambda_b)`.
fn newton_matrix(fa: &Eval, fb: &Eval, lam: &[f64; 2], g: &[f64; 2]) -> SMatrix<f64, 6, 6> {
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    let h = fa.hess * lam[0] + fb.hess * lam[1];
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
    for (c, (e, l, gi)) in [(fa, lam[0], g[0]), (fb, lam[1], g[1])]
        .into_iter()
        .enumerate()
    {
        // Column of Dg^T and row of -diag(lambda) Dg; Dg_i = (grad f_i, -1).
        m.fixed_view_mut::<3, 1>(0, 4 + c).copy_from(&e.grad);
        m[(3, 4 + c)] = -1.0;
        m.fixed_view_mut::<1, 3>(4 + c, 0)
            .copy_from(&(-e.grad.transpose() * l));
        m[(4 + c, 3)] = l;
        m[(4 + c, 4 + c)] = -gi;
    }
    m
}

/// The largest step up to 1 along `dl` that keeps both multipliers `lam` positive.
fn positive_step(lam: &[f64; 2], dl: &[f64; 2]) -> f64 {
    let mut s: f64 = 1.0;
    for i in 0..2 {
        if dl[i] < 0.0 {
            s = s.min(-lam[i] / dl[i]);
        }
    }
    s
}

/// The first of `trial(s)`, `trial(s / 2)`, … (60 halvings at most) that is accepted.
fn backtrack<T>(mut s: f64, trial: impl Fn(f64) -> Option<T>) -> Option<T> {
    for _ in 0..60 {
        if let Some(next) = trial(s) {
            return Some(next);
        }
        s *= 0.5;
    }
    None
}

/// `[grad t + sum lambda_i grad g_i; -lambda_i g_i - 1/tau]`.
fn residual(fa: &Eval, fb: &Eval, lam: &[f64; 2], g: &[f64; 2], tau: f64) -> SVector<f64, 6> {
    let gx = fa.grad * lam[0] + fb.grad * lam[1];
    SVector::<f64, 6>::from_column_slice(&[
        gx.x,
        gx.y,
        gx.z,
        1.0 - lam[0] - lam[1],
        -lam[0] * g[0] - 1.0 / tau,
        -lam[1] * g[1] - 1.0 / tau,
    ])
}
