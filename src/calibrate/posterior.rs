//! Surrogate fitting from the history and the posterior over the parameters.
//!
//! Likelihood of target t at θ: Normal(target mean; μ_t(θ), sd_t²/n_t +
//! σ²_t(θ)) with μ_t, σ²_t the GP's latent mean and variance, i.e. the mean
//! of the measurements against the surrogate's simulated mean; the heap
//! scatter of single runs is not part of it. Its log is multiplied by the
//! target's weight; the prior is uniform on the bounds.

use super::design::{default_cells, evaluation_points, from_unit, to_unit};
use super::gp::Gp;
use super::{PosteriorSummary, Round, Settings};

/// Prior degrees of freedom of the pooled within-point variance when a
/// point's own replicate variance is shrunk toward it. With the usual 2–4
/// replicates a point's own variance is a weak estimate, and weighting
/// points by noisy variances makes the fit overconfident; 10 (about five
/// points' worth) kept the synthetic coverage near nominal where 4 fell short.
const POOL_DOF: f64 = 10.0;
/// Cells below exp(-SUPPORT_LOG) of the peak are outside the support.
const SUPPORT_LOG: f64 = 20.0;
/// At most this many refinement stages (the full bounds included).
const MAX_STAGES: usize = 4;

/// One target's simulated point means at the distinct points seen.
#[derive(Debug, Clone)]
pub(super) struct TargetData {
    /// Points in parameter units and in unit coordinates.
    pub x: Vec<Vec<f64>>,
    pub u: Vec<Vec<f64>>,
    pub mean: Vec<f64>,
    /// Variance of each point mean: shrunk replicate variance / k.
    pub var_mean: Vec<f64>,
    pub k: Vec<u32>,
    /// Pooled within-point variance of single runs, if any replicates.
    pub pool: Option<f64>,
}

/// The surrogates of all targets.
#[derive(Debug, Clone)]
pub(super) struct Model {
    pub data: Vec<TargetData>,
    pub gps: Vec<Option<Gp>>,
    /// Variance of the mean of a new point run with `seeds_per_point` seeds.
    pub new_point_var: Vec<f64>,
}

/// Weighted points covering the posterior's support (unit coordinates).
#[derive(Debug, Clone)]
pub(super) struct Cloud {
    pub pts: Vec<Vec<f64>>,
    pub logw: Vec<f64>,
    /// Cells per dimension when `pts` is a full grid (d ≤ 2).
    pub shape: Option<Vec<usize>>,
    /// The box the points fill.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

pub(super) fn bounds(settings: &Settings) -> Vec<(f64, f64)> {
    settings.parameters.iter().map(|p| (p.lo, p.hi)).collect()
}

fn same_point(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
}

/// Distinct points (bitwise equal x are one point) with all their values.
fn distinct_points(n_targets: usize, history: &[Round]) -> Vec<(Vec<f64>, Vec<Vec<f64>>)> {
    let mut out: Vec<(Vec<f64>, Vec<Vec<f64>>)> = Vec::new();
    for res in history.iter().flat_map(|r| &r.results) {
        let idx = match out.iter().position(|(x, _)| same_point(x, &res.x)) {
            Some(i) => i,
            None => {
                out.push((res.x.clone(), vec![Vec::new(); n_targets]));
                out.len() - 1
            }
        };
        for (t, vals) in res.values.iter().enumerate().take(n_targets) {
            out[idx].1[t].extend(vals.iter().copied().filter(|v| v.is_finite()));
        }
    }
    out
}

fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s2 = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, s2)
}

/// A point's replicate variance `s2` (`nu` degrees of freedom) shrunk
/// toward the pooled within-point variance.
pub(super) fn shrunk_variance(nu: f64, s2: f64, pool: Option<f64>) -> f64 {
    pool.map_or(s2, |p| (nu * s2 + POOL_DOF * p) / (nu + POOL_DOF))
}

/// Point means and their variances per target.
pub(super) fn aggregate(settings: &Settings, history: &[Round]) -> Vec<TargetData> {
    let b = bounds(settings);
    let pts = distinct_points(settings.targets.len(), history);
    (0..settings.targets.len())
        .map(|t| {
            let groups: Vec<(&Vec<f64>, &Vec<f64>)> = pts
                .iter()
                .filter(|(_, v)| !v[t].is_empty())
                .map(|(x, v)| (x, &v[t]))
                .collect();
            let stats: Vec<(f64, f64)> = groups.iter().map(|(_, v)| mean_var(v)).collect();
            let dof: f64 = groups.iter().map(|(_, v)| v.len() as f64 - 1.0).sum();
            let ss: f64 = groups
                .iter()
                .zip(&stats)
                .map(|((_, v), s)| (v.len() as f64 - 1.0) * s.1)
                .sum();
            // Posterior mean of the run variance given the pooled estimate
            // (Jeffreys prior): ν s²/(ν − 2), so few replicates do not make
            // the surrogate overconfident.
            let pool = (dof > 0.0).then(|| ss / dof * dof.max(3.0) / (dof.max(3.0) - 2.0));
            let var_mean = groups
                .iter()
                .zip(&stats)
                .map(|((_, v), s)| {
                    shrunk_variance(v.len() as f64 - 1.0, s.1, pool) / v.len() as f64
                })
                .collect();
            TargetData {
                x: groups.iter().map(|(x, _)| x.to_vec()).collect(),
                u: groups.iter().map(|(x, _)| to_unit(x, &b)).collect(),
                mean: stats.iter().map(|s| s.0).collect(),
                var_mean,
                k: groups.iter().map(|(_, v)| v.len() as u32).collect(),
                pool,
            }
        })
        .collect()
}

/// Fits one GP per target to the history.
pub(super) fn fit_model(settings: &Settings, history: &[Round]) -> Model {
    let data = aggregate(settings, history);
    let k = f64::from(settings.seeds_per_point.max(1));
    let mut gps = Vec::new();
    let mut new_point_var = Vec::new();
    for td in &data {
        let (gp, single_run_var) = match td.pool {
            Some(p) => (Gp::fit(&td.u, &td.mean, &td.var_mean), p),
            None => {
                let gp = Gp::fit_unknown_noise(&td.u, &td.mean);
                let v = gp.as_ref().map_or(0.0, |g| g.extra_noise_var());
                (gp, v)
            }
        };
        gps.push(gp);
        new_point_var.push(single_run_var / k);
    }
    Model {
        data,
        gps,
        new_point_var,
    }
}

/// Log-likelihood (weighted, up to a constant) at unit-cube points.
pub(super) fn log_lik(gps: &[Option<Gp>], settings: &Settings, pts: &[Vec<f64>]) -> Vec<f64> {
    let mut ll = vec![0.0; pts.len()];
    for (gp, tg) in gps.iter().zip(&settings.targets) {
        let Some(gp) = gp else { continue };
        let target_var = tg.sd * tg.sd / f64::from(tg.n.max(1));
        let (mu, var) = gp.predict(pts);
        for ((l, m), v) in ll.iter_mut().zip(&mu).zip(&var) {
            let s2 = (target_var + v).max(1e-12);
            *l += tg.weight * (-0.5 * (tg.mean - m).powi(2) / s2 - 0.5 * s2.ln());
        }
    }
    // A non-finite value (bad input) counts as impossible, not as NaN.
    ll.into_iter()
        .map(|l| if l.is_nan() { f64::NEG_INFINITY } else { l })
        .collect()
}

/// Spacing of the stage's points per dimension (a generous one for samples).
fn spacing(c: &Cloud) -> Vec<f64> {
    let d = c.lo.len();
    let per_dim = match &c.shape {
        Some(s) => s[0] as f64,
        None => (c.pts.len() as f64).powf(1.0 / d as f64) / 2.0,
    };
    c.lo.iter()
        .zip(&c.hi)
        .map(|(l, h)| (h - l) / per_dim)
        .collect()
}

/// The box holding every point of non-negligible weight, one spacing wider.
fn support_box(c: &Cloud) -> (Vec<f64>, Vec<f64>) {
    let top = c.logw.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return (c.lo.clone(), c.hi.clone());
    }
    let h = spacing(c);
    let d = c.lo.len();
    let (mut lo, mut hi) = (vec![f64::INFINITY; d], vec![f64::NEG_INFINITY; d]);
    for (p, w) in c.pts.iter().zip(&c.logw) {
        if *w >= top - SUPPORT_LOG {
            for j in 0..d {
                lo[j] = lo[j].min(p[j]);
                hi[j] = hi[j].max(p[j]);
            }
        }
    }
    for j in 0..d {
        lo[j] = (lo[j] - h[j]).max(c.lo[j]);
        hi[j] = (hi[j] + h[j]).min(c.hi[j]);
    }
    (lo, hi)
}

fn stage(
    gps: &[Option<Gp>],
    settings: &Settings,
    lo: Vec<f64>,
    hi: Vec<f64>,
    cells: usize,
) -> Cloud {
    let (pts, shape) = evaluation_points(&lo, &hi, cells);
    let logw = log_lik(gps, settings, &pts);
    Cloud {
        pts,
        logw,
        shape,
        lo,
        hi,
    }
}

/// The posterior on the full bounds (no refinement), e.g. for charts.
pub(super) fn full_grid(gps: &[Option<Gp>], settings: &Settings, cells: usize) -> Cloud {
    let d = settings.parameters.len();
    stage(gps, settings, vec![0.0; d], vec![1.0; d], cells)
}

/// The posterior, refined onto its support: each stage re-evaluates a box
/// around the previous stage's non-negligible points while that box is
/// much smaller, so a narrow posterior is still resolved.
pub(super) fn evaluate(model: &Model, settings: &Settings) -> Cloud {
    let d = settings.parameters.len();
    let cells = default_cells(d);
    let mut cloud = full_grid(&model.gps, settings, cells);
    for _ in 1..MAX_STAGES {
        let (lo, hi) = support_box(&cloud);
        let vol = |l: &[f64], h: &[f64]| l.iter().zip(h).map(|(a, b)| b - a).product::<f64>();
        if vol(&lo, &hi) > 0.5 * vol(&cloud.lo, &cloud.hi) {
            break;
        }
        cloud = stage(&model.gps, settings, lo, hi, cells);
    }
    cloud
}

/// Normalised weights of a cloud.
pub(super) fn weights(logw: &[f64]) -> Vec<f64> {
    let top = logw.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return vec![1.0 / logw.len() as f64; logw.len()];
    }
    let w: Vec<f64> = logw.iter().map(|l| (l - top).exp()).collect();
    let total: f64 = w.iter().sum();
    w.into_iter().map(|v| v / total).collect()
}

/// Mean, sd, correlation and MAP in parameter units.
pub(super) fn summarize_cloud(c: &Cloud, settings: &Settings) -> PosteriorSummary {
    let b = bounds(settings);
    let d = b.len();
    let w = weights(&c.logw);
    let xs: Vec<Vec<f64>> = c.pts.iter().map(|u| from_unit(u, &b)).collect();
    let mut mean = vec![0.0; d];
    for (x, wi) in xs.iter().zip(&w) {
        for j in 0..d {
            mean[j] += wi * x[j];
        }
    }
    let mut cov = vec![vec![0.0; d]; d];
    for (x, wi) in xs.iter().zip(&w) {
        for a in 0..d {
            for bb in 0..d {
                cov[a][bb] += wi * (x[a] - mean[a]) * (x[bb] - mean[bb]);
            }
        }
    }
    let sd: Vec<f64> = (0..d).map(|j| cov[j][j].max(0.0).sqrt()).collect();
    let correlation = (0..d)
        .map(|a| {
            (0..d)
                .map(|bb| match (a == bb, sd[a] * sd[bb]) {
                    (true, _) => 1.0,
                    (false, s) if s > 0.0 => cov[a][bb] / s,
                    _ => 0.0,
                })
                .collect()
        })
        .collect();
    let imax = (0..w.len()).fold(0, |best, i| if w[i] > w[best] { i } else { best });
    PosteriorSummary {
        mean,
        sd,
        correlation,
        map: xs[imax].clone(),
    }
}
