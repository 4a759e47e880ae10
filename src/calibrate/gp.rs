//! Gaussian-process regression with known per-point noise.
//!
//! Model: y_i = m(x_i) + f(x_i) + e_i with a constant or linear mean
//! m(x) = F(x)β (β by generalised least squares, i.e. universal kriging), a
//! Matérn-5/2 kernel with one length scale per input dimension, and
//! e_i ~ N(0, noise_i) with noise_i given (the variance of a point mean).
//! Inputs live in the unit cube; outputs are standardised internally.
//! Hyperparameters maximise the restricted (REML) likelihood, found by a
//! deterministic pattern search from fixed starts within fixed bounds.

use nalgebra::{Cholesky, DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Length-scale bounds in unit coordinates: wide enough for a nearly
/// linear response, narrow enough that the fit cannot collapse onto noise.
const LEN_BOUNDS: (f64, f64) = (0.05, 5.0);
/// Signal-variance bounds in standardised output units.
const SIGNAL_BOUNDS: (f64, f64) = (1e-4, 1e2);
/// Bounds of the estimated common noise (only without replicates).
const EXTRA_BOUNDS: (f64, f64) = (1e-6, 1.0);
/// Diagonal jitter relative to the signal variance, for conditioning.
const JITTER: f64 = 1e-8;
/// Largest leave-one-out variance inflation.
const MAX_VAR_SCALE: f64 = 10.0;
/// Pattern-search limits.
const MIN_STEP: f64 = 0.02;
const MAX_EVALS: usize = 400;

/// Kernel hyperparameters, in standardised output units.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Hyper {
    pub signal_var: f64,
    pub length: Vec<f64>,
    /// A common noise variance added to every point (0 unless estimated).
    pub extra_noise: f64,
}

/// A fitted Gaussian process; see the module documentation.
#[derive(Debug, Clone)]
pub struct Gp {
    x: Vec<Vec<f64>>,
    /// Standardised outputs and noise variances.
    y: Vec<f64>,
    noise: Vec<f64>,
    shift: f64,
    scale: f64,
    hyper: Hyper,
    trend: bool,
    fac: Factor,
    /// Multiplies the latent variance; see [`Gp::variance_scale`].
    var_scale: f64,
}

/// Cholesky factors and GLS solution for one set of hyperparameters.
#[derive(Debug, Clone)]
struct Factor {
    /// Lower Cholesky factor of K = kernel + noise.
    l: DMatrix<f64>,
    /// K⁻¹ (y − Fβ).
    alpha: DVector<f64>,
    beta: DVector<f64>,
    /// L⁻¹ F.
    g: DMatrix<f64>,
    /// Lower Cholesky factor of Fᵀ K⁻¹ F.
    w: DMatrix<f64>,
    reml: f64,
}

fn matern52(a: &[f64], b: &[f64], h: &Hyper) -> f64 {
    let r2: f64 = a
        .iter()
        .zip(b)
        .zip(&h.length)
        .map(|((p, q), l)| ((p - q) / l).powi(2))
        .sum();
    let s = (5.0 * r2).sqrt();
    h.signal_var * (1.0 + s + s * s / 3.0) * (-s).exp()
}

fn basis(x: &[f64], trend: bool) -> Vec<f64> {
    let mut f = vec![1.0];
    if trend {
        f.extend_from_slice(x);
    }
    f
}

fn basis_matrix(x: &[Vec<f64>], trend: bool) -> DMatrix<f64> {
    let p = if trend { x[0].len() + 1 } else { 1 };
    DMatrix::from_fn(x.len(), p, |i, j| basis(&x[i], trend)[j])
}

fn cross_kernel(a: &[Vec<f64>], b: &[Vec<f64>], h: &Hyper) -> DMatrix<f64> {
    DMatrix::from_fn(a.len(), b.len(), |i, j| matern52(&a[i], &b[j], h))
}

impl Factor {
    fn new(x: &[Vec<f64>], y: &[f64], noise: &[f64], h: &Hyper, trend: bool) -> Option<Self> {
        let mut k = cross_kernel(x, x, h);
        for (i, nv) in noise.iter().enumerate() {
            k[(i, i)] += nv + h.extra_noise + JITTER * h.signal_var;
        }
        let l = Cholesky::new(k)?.l();
        let g = l.solve_lower_triangular(&basis_matrix(x, trend))?;
        let z = l.solve_lower_triangular(&DVector::from_column_slice(y))?;
        let wch = Cholesky::new(g.transpose() * &g)?;
        let beta = wch.solve(&(g.transpose() * &z));
        let resid = &z - &g * &beta;
        let alpha = l.tr_solve_lower_triangular(&resid)?;
        let w = wch.l();
        let log_diag = |m: &DMatrix<f64>| m.diagonal().iter().map(|v| v.ln()).sum::<f64>();
        let reml = -0.5 * resid.norm_squared() - log_diag(&l) - log_diag(&w);
        reml.is_finite().then_some(Factor {
            l,
            alpha,
            beta,
            g,
            w,
            reml,
        })
    }

    /// Mean squared standardised leave-one-out residual (β re-estimated
    /// without the point): z_i = α_i / sqrt(P_ii) with
    /// P = K⁻¹ − K⁻¹F(FᵀK⁻¹F)⁻¹FᵀK⁻¹, so that Py = α.
    fn loo_mean_square(&self) -> f64 {
        let n = self.l.nrows();
        let Some(linv) = self.l.solve_lower_triangular(&DMatrix::identity(n, n)) else {
            return 1.0;
        };
        let kinv = linv.transpose() * &linv;
        let h = self
            .w
            .solve_lower_triangular_unchecked(&(self.g.transpose() * &linv));
        let p = kinv - h.transpose() * &h;
        let z2: Vec<f64> = (0..n)
            .filter(|&i| p[(i, i)] > 0.0)
            .map(|i| self.alpha[i].powi(2) / p[(i, i)])
            .collect();
        if z2.is_empty() {
            1.0
        } else {
            z2.iter().sum::<f64>() / z2.len() as f64
        }
    }
}

/// Maximises `f` over the box `[lo, hi]` by coordinate pattern search.
fn pattern_search(
    f: &dyn Fn(&[f64]) -> f64,
    start: Vec<f64>,
    lo: &[f64],
    hi: &[f64],
) -> (Vec<f64>, f64) {
    let mut p = start;
    let mut best = f(&p);
    let mut step = 1.0;
    let mut evals = 1;
    while step > MIN_STEP && evals < MAX_EVALS {
        let mut improved = false;
        for j in 0..p.len() {
            for dir in [1.0, -1.0] {
                let mut c = p.clone();
                c[j] = (p[j] + dir * step).clamp(lo[j], hi[j]);
                if c[j] == p[j] {
                    continue;
                }
                let v = f(&c);
                evals += 1;
                if v > best {
                    (p, best, improved) = (c, v, true);
                    break;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    (p, best)
}

fn unpack(p: &[f64], d: usize, estimate_extra: bool) -> Hyper {
    Hyper {
        signal_var: p[0].exp(),
        length: p[1..=d].iter().map(|v| v.exp()).collect(),
        extra_noise: if estimate_extra { p[d + 1].exp() } else { 0.0 },
    }
}

/// REML-optimal hyperparameters from a few fixed starts.
fn optimise(x: &[Vec<f64>], y: &[f64], noise: &[f64], trend: bool, estimate_extra: bool) -> Hyper {
    let d = x[0].len();
    let mut lo = vec![SIGNAL_BOUNDS.0.ln()];
    let mut hi = vec![SIGNAL_BOUNDS.1.ln()];
    lo.extend(std::iter::repeat_n(LEN_BOUNDS.0.ln(), d));
    hi.extend(std::iter::repeat_n(LEN_BOUNDS.1.ln(), d));
    if estimate_extra {
        lo.push(EXTRA_BOUNDS.0.ln());
        hi.push(EXTRA_BOUNDS.1.ln());
    }
    let obj = |p: &[f64]| {
        Factor::new(x, y, noise, &unpack(p, d, estimate_extra), trend)
            .map_or(f64::NEG_INFINITY, |f| f.reml)
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for (sf2, len) in [(1.0f64, 0.2f64), (1.0, 0.6), (0.3, 2.0)] {
        let mut start = vec![sf2.ln()];
        start.extend(std::iter::repeat_n(len.ln(), d));
        if estimate_extra {
            start.push(0.1f64.ln());
        }
        let (p, v) = pattern_search(&obj, start, &lo, &hi);
        if best.as_ref().is_none_or(|(_, b)| v > *b) {
            best = Some((p, v));
        }
    }
    let (p, _) = best.expect("at least one start");
    unpack(&p, d, estimate_extra)
}

impl Gp {
    /// Fits a GP to `y` at unit-cube inputs `x`, where `noise[i]` is the
    /// known variance of `y[i]`. `None` without data or on numerical failure.
    pub fn fit(x: &[Vec<f64>], y: &[f64], noise: &[f64]) -> Option<Self> {
        Self::fit_inner(x, y, noise, false)
    }

    /// Like [`Gp::fit`], but with an unknown common noise variance that is
    /// estimated with the other hyperparameters (for data without replicates).
    pub fn fit_unknown_noise(x: &[Vec<f64>], y: &[f64]) -> Option<Self> {
        Self::fit_inner(x, y, &vec![0.0; y.len()], true)
    }

    fn fit_inner(x: &[Vec<f64>], y: &[f64], noise: &[f64], estimate_extra: bool) -> Option<Self> {
        let n = y.len();
        if n == 0 || x.len() != n || noise.len() != n {
            return None;
        }
        let shift = y.iter().sum::<f64>() / n as f64;
        let var = y.iter().map(|v| (v - shift).powi(2)).sum::<f64>() / n as f64;
        let mean_noise = noise.iter().sum::<f64>() / n as f64;
        let scale = [var.sqrt(), mean_noise.sqrt(), 1.0]
            .into_iter()
            .find(|s| *s > 1e-12)
            .unwrap_or(1.0);
        let ys: Vec<f64> = y.iter().map(|v| (v - shift) / scale).collect();
        let ns: Vec<f64> = noise.iter().map(|v| v / (scale * scale)).collect();
        // A linear trend needs a few points beyond its coefficients.
        let trend = n >= x[0].len() + 3;
        let hyper = optimise(x, &ys, &ns, trend, estimate_extra);
        let fac = Factor::new(x, &ys, &ns, &hyper, trend)?;
        // A model check that only ever widens: when the data scatter more
        // around the leave-one-out predictions than the model claims (noise
        // or smoothness misjudged), the latent variance is inflated to match.
        let var_scale = fac.loo_mean_square().clamp(1.0, MAX_VAR_SCALE);
        Some(Gp {
            var_scale,
            x: x.to_vec(),
            y: ys,
            noise: ns,
            shift,
            scale,
            hyper,
            trend,
            fac,
        })
    }

    /// The same GP (same hyperparameters and scaling) with one more
    /// observation `y` of variance `noise` at `x`.
    pub fn with_point(&self, x: &[f64], y: f64, noise: f64) -> Option<Self> {
        let mut g = self.clone();
        g.x.push(x.to_vec());
        g.y.push((y - self.shift) / self.scale);
        g.noise.push(noise / (self.scale * self.scale));
        g.fac = Factor::new(&g.x, &g.y, &g.noise, &g.hyper, g.trend)?;
        Some(g)
    }

    pub fn hyper(&self) -> &Hyper {
        &self.hyper
    }

    /// Factor (≥ 1) applied to the latent variance: the mean squared
    /// standardised leave-one-out residual of the fit, when above 1.
    pub fn variance_scale(&self) -> f64 {
        self.var_scale
    }

    /// The estimated common noise variance in output units (0 if not estimated).
    pub fn extra_noise_var(&self) -> f64 {
        self.hyper.extra_noise * self.scale * self.scale
    }

    /// L⁻¹ K(X, pts) and the mean-function correction W⁻¹ (F(pts)ᵀ − GᵀV).
    fn projections(&self, pts: &[Vec<f64>]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let ks = cross_kernel(&self.x, pts, &self.hyper);
        let v = self.fac.l.solve_lower_triangular_unchecked(&ks);
        let r = basis_matrix(pts, self.trend).transpose() - self.fac.g.transpose() * &v;
        let s = self.fac.w.solve_lower_triangular_unchecked(&r);
        (ks, v, s)
    }

    fn mean_of(&self, pts: &[Vec<f64>], ks: &DMatrix<f64>) -> Vec<f64> {
        let m = basis_matrix(pts, self.trend) * &self.fac.beta + ks.transpose() * &self.fac.alpha;
        m.iter().map(|v| self.shift + self.scale * v).collect()
    }

    /// Latent (noise-free) mean and variance at unit-cube points.
    pub fn predict(&self, pts: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        if pts.is_empty() {
            return (vec![], vec![]);
        }
        let (ks, v, s) = self.projections(pts);
        let s2 = self.scale * self.scale * self.var_scale;
        let var = (0..pts.len())
            .map(|j| {
                let prior = self.hyper.signal_var;
                let reduced = v.column(j).norm_squared();
                let trend = s.column(j).norm_squared();
                (s2 * (prior - reduced + trend)).max(0.0)
            })
            .collect();
        (self.mean_of(pts, &ks), var)
    }

    /// Latent mean at `pts` and latent covariance matrix between them.
    pub fn predict_cov(&self, pts: &[Vec<f64>]) -> (Vec<f64>, DMatrix<f64>) {
        let (ks, v, s) = self.projections(pts);
        let prior = cross_kernel(pts, pts, &self.hyper);
        let cov = (prior - v.transpose() * &v + s.transpose() * &s)
            * (self.scale * self.scale * self.var_scale);
        (self.mean_of(pts, &ks), cov)
    }
}
