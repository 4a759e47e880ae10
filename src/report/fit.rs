//! The size-effect fit `alpha(N) = a + b exp(c N)` (docs/physics.md#analyses): nonlinear
//! least squares by Levenberg–Marquardt, standard errors from `s^2 (J^T J)^-1`, and
//! `alpha(inf) = a`.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// A fitted size effect.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SizeFit {
    pub a: f64,
    pub b: f64,
    /// Per grain (1/N).
    pub c: f64,
    pub se_a: f64,
    pub se_b: f64,
    pub se_c: f64,
    /// Points fitted, and the residual sum of squares.
    pub n: usize,
    pub rss: f64,
}

impl SizeFit {
    pub fn eval(&self, n: f64) -> f64 {
        self.a + self.b * (self.c * n).exp()
    }

    /// `alpha(inf) = a` with its standard error, when the curve decays (`c < 0`).
    pub fn alpha_inf(&self) -> Option<(f64, f64)> {
        (self.c < 0.0).then_some((self.a, self.se_a))
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error(
        "the size-effect fit needs at least 4 runs over 3 distinct sample sizes, got {points} runs over {sizes}"
    )]
    TooFewPoints { points: usize, sizes: usize },
    #[error("the size-effect fit did not converge (singular normal matrix)")]
    Singular,
}

/// Fits `(N, alpha)` points. `N` is scaled by its largest value inside, so the problem is
/// well conditioned whatever the sample sizes.
pub fn fit_size_effect(points: &[(f64, f64)]) -> Result<SizeFit, FitError> {
    let mut sizes: Vec<f64> = points.iter().map(|p| p.0).collect();
    sizes.sort_by(f64::total_cmp);
    sizes.dedup();
    if points.len() < 4 || sizes.len() < 3 {
        return Err(FitError::TooFewPoints {
            points: points.len(),
            sizes: sizes.len(),
        });
    }
    let scale = sizes[sizes.len() - 1].abs().max(f64::MIN_POSITIVE);
    let u: Vec<(f64, f64)> = points.iter().map(|&(n, y)| (n / scale, y)).collect();
    let mut p = start(&u);
    let mut rss = residual_ss(&u, &p);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        let (jtj, jtr) = normal_equations(&u, &p);
        let mut damped = jtj;
        for i in 0..3 {
            damped[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
        }
        let Some(step) = damped.lu().solve(&jtr) else {
            lambda *= 10.0;
            continue;
        };
        let trial = p + step;
        let trial_rss = residual_ss(&u, &trial);
        if trial_rss.is_finite() && trial_rss <= rss {
            let done = (rss - trial_rss) <= 1e-14 * rss.max(1e-300) && step.norm() < 1e-10;
            p = trial;
            rss = trial_rss;
            lambda = (lambda / 10.0).max(1e-12);
            if done {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    let (jtj, _) = normal_equations(&u, &p);
    let cov = jtj.try_inverse().ok_or(FitError::Singular)?;
    let s2 = rss / (u.len() - 3) as f64;
    let se = |i: usize| (s2 * cov[(i, i)]).max(0.0).sqrt();
    Ok(SizeFit {
        a: p[0],
        b: p[1],
        c: p[2] / scale,
        se_a: se(0),
        se_b: se(1),
        se_c: se(2) / scale,
        n: u.len(),
        rss,
    })
}

fn model(p: &Vector3<f64>, u: f64) -> f64 {
    p[0] + p[1] * (p[2] * u).exp()
}

fn residual_ss(u: &[(f64, f64)], p: &Vector3<f64>) -> f64 {
    u.iter().map(|&(x, y)| (y - model(p, x)).powi(2)).sum()
}

/// `J^T J` and `J^T r` with `r = y - model`.
fn normal_equations(u: &[(f64, f64)], p: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let mut jtj = Matrix3::zeros();
    let mut jtr = Vector3::zeros();
    for &(x, y) in u {
        let e = (p[2] * x).exp();
        let j = Vector3::new(1.0, e, p[1] * x * e);
        jtj += j * j.transpose();
        jtr += j * (y - model(p, x));
    }
    (jtj, jtr)
}

/// The best of a grid of decay rates, each with `a` and `b` from linear least squares.
fn start(u: &[(f64, f64)]) -> Vector3<f64> {
    let mut best = (f64::INFINITY, Vector3::new(0.0, 0.0, -1.0));
    for k in -40..=40 {
        let c = if k == 0 { continue } else { f64::from(k) * 0.5 };
        let n = u.len() as f64;
        let (mut se, mut see, mut sy, mut sey) = (0.0, 0.0, 0.0, 0.0);
        for &(x, y) in u {
            let e = (c * x).exp();
            se += e;
            see += e * e;
            sy += y;
            sey += e * y;
        }
        let det = n * see - se * se;
        if det.abs() < 1e-300 || !det.is_finite() {
            continue;
        }
        let b = (n * sey - se * sy) / det;
        let a = (sy - b * se) / n;
        let p = Vector3::new(a, b, c);
        let rss = residual_ss(u, &p);
        if rss < best.0 {
            best = (rss, p);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn needs_three_sizes() {
        let pts = [(200.0, 30.0), (200.0, 31.0), (300.0, 29.0), (300.0, 29.5)];
        assert_eq!(
            fit_size_effect(&pts),
            Err(FitError::TooFewPoints {
                points: 4,
                sizes: 2
            })
        );
    }

    #[test]
    fn exact_data_is_recovered() {
        let truth = |n: f64| 28.0 + 6.0 * (-1e-4 * n).exp();
        let pts: Vec<(f64, f64)> = [2150.0, 5000.0, 10000.0, 20000.0, 50000.0]
            .iter()
            .map(|&n| (n, truth(n)))
            .collect();
        let f = fit_size_effect(&pts).unwrap();
        assert!((f.a - 28.0).abs() < 1e-6, "{f:?}");
        assert!((f.b - 6.0).abs() < 1e-6, "{f:?}");
        assert!((f.c + 1e-4).abs() < 1e-10, "{f:?}");
        assert!(f.rss < 1e-12);
    }
}
