//! Choice of the next explore points.
//!
//! Criterion: the posterior-expected reduction of the log likelihood
//! variance. For a candidate c, adding a k-replicate run there would lower
//! the surrogate variance at θ by Δ_t(θ; c) = Cov_t(θ, c)² / (σ²_t(c) + τ²_t)
//! (τ²_t: variance of a k-replicate point mean). Since the width of the
//! likelihood of target t at θ scales with σ²_t(θ) + v_t (v_t = sd²/n of the
//! target), the score is
//!   S(c) = Σ_t w_t Σ_θ p(θ) Δ_t(θ; c) / (σ²_t(θ) + v_t),
//! the first-order drop of E_p[log(σ²_t + v_t)], i.e. of the posterior's
//! log width. Batches are built greedily with the kriging believer: the
//! chosen point is added to every GP as a pseudo-observation at its
//! predicted mean with noise τ²_t, the posterior weights are updated, and
//! the next point is chosen.

use super::Settings;
use super::gp::Gp;
use super::posterior::{Cloud, Model, log_lik, weights};

/// Size of the systematic resample of the posterior that serves both as
/// the candidate set and as the quadrature of the expectation.
const REPRESENTATIVES: usize = 300;

/// Deterministic systematic resampling: distinct cell indices and their
/// shares of the `REPRESENTATIVES` draws.
fn representatives(w: &[f64]) -> (Vec<usize>, Vec<f64>) {
    let mut idx: Vec<usize> = Vec::new();
    let mut share: Vec<f64> = Vec::new();
    let mut cum = 0.0;
    let mut i = 0;
    for r in 0..REPRESENTATIVES {
        let u = (r as f64 + 0.5) / REPRESENTATIVES as f64;
        while i + 1 < w.len() && cum + w[i] < u {
            cum += w[i];
            i += 1;
        }
        if idx.last() == Some(&i) {
            *share.last_mut().expect("pushed with idx") += 1.0 / REPRESENTATIVES as f64;
        } else {
            idx.push(i);
            share.push(1.0 / REPRESENTATIVES as f64);
        }
    }
    (idx, share)
}

/// S(c) for every representative c (see the module documentation).
fn scores(
    gps: &[Option<Gp>],
    settings: &Settings,
    pts: &[Vec<f64>],
    p: &[f64],
    tau2: &[f64],
) -> Vec<f64> {
    let m = pts.len();
    let mut s = vec![0.0; m];
    for (t, (gp, tg)) in gps.iter().zip(&settings.targets).enumerate() {
        let Some(gp) = gp else { continue };
        let target_var = tg.sd * tg.sd / f64::from(tg.n.max(1));
        let (_, cov) = gp.predict_cov(pts);
        let we: Vec<f64> = (0..m)
            .map(|e| p[e] / (cov[(e, e)].max(0.0) + target_var).max(1e-12))
            .collect();
        for (c, sc) in s.iter_mut().enumerate() {
            let denom = (cov[(c, c)].max(0.0) + tau2[t]).max(1e-300);
            let gain: f64 = (0..m).map(|e| we[e] * cov[(c, e)].powi(2)).sum();
            *sc += tg.weight * gain / denom;
        }
    }
    s
}

/// Adds a pseudo-observation at `x` to every GP (kriging believer).
fn believe(gps: &mut [Option<Gp>], x: &[f64], tau2: &[f64]) {
    for (g, t2) in gps.iter_mut().zip(tau2) {
        if let Some(gp) = g {
            let (mu, _) = gp.predict(&[x.to_vec()]);
            if let Some(next) = gp.with_point(x, mu[0], *t2) {
                *gp = next;
            }
        }
    }
}

/// Up to `count` distinct points (unit coordinates) for the next round.
pub(super) fn next_points(
    model: &Model,
    cloud: &Cloud,
    settings: &Settings,
    count: usize,
) -> Vec<Vec<f64>> {
    let (idx, mut p) = representatives(&weights(&cloud.logw));
    let pts: Vec<Vec<f64>> = idx.iter().map(|&i| cloud.pts[i].clone()).collect();
    let mut gps = model.gps.clone();
    let mut ll = log_lik(&gps, settings, &pts);
    let mut chosen: Vec<usize> = Vec::new();
    for _ in 0..count {
        let s = scores(&gps, settings, &pts, &p, &model.new_point_var);
        let best = (0..pts.len())
            .filter(|c| !chosen.contains(c) && s[*c].is_finite())
            .max_by(|a, b| s[*a].total_cmp(&s[*b]).then(b.cmp(a)));
        let Some(best) = best else { break };
        chosen.push(best);
        believe(&mut gps, &pts[best], &model.new_point_var);
        // The believed point sharpens the posterior: reweight the sample.
        let next_ll = log_lik(&gps, settings, &pts);
        let diff: Vec<f64> = next_ll.iter().zip(&ll).map(|(a, b)| a - b).collect();
        let top = diff.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        for (pi, d) in p.iter_mut().zip(&diff) {
            *pi *= (d - top).exp();
        }
        let total: f64 = p.iter().sum();
        p.iter_mut().for_each(|v| *v /= total);
        ll = next_ll;
    }
    chosen.into_iter().map(|c| pts[c].clone()).collect()
}
