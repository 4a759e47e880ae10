//! The decision logic: what to run next, and when to stop.
//!
//! Round 0 is a space-filling design. After each later round the GPs and
//! the posterior are refitted from the whole history. Once every
//! parameter's posterior sd is below its tolerance the posterior mean is
//! re-run with fresh seeds (Confirm); if the sd's are still below tolerance
//! after that round is included, the campaign has converged. The posterior
//! mean, not the MAP, is confirmed: it is the estimate reported with the
//! sd's (it minimises the expected squared error), and it is less sensitive
//! to the grid or sample the density is evaluated on. A budget that cannot
//! hold another round ends the campaign with the posterior mean.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::acquisition::next_points;
use super::design::{from_unit, unit_design};
use super::posterior::{self, Cloud, Model, bounds, evaluate, fit_model, summarize_cloud, weights};
use super::{
    Outcome, PosteriorSummary, Request, Round, RoundKind, Settings, Step, StopReason, Warning,
};

/// A confirmation disagrees beyond this many combined standard errors.
const CONFIRM_SIGMAS: f64 = 3.0;

/// The surrogates and posterior after some rounds.
pub(super) struct State {
    pub model: Model,
    pub cloud: Cloud,
    pub summary: PosteriorSummary,
}

pub(super) fn analyse(settings: &Settings, history: &[Round]) -> State {
    let model = fit_model(settings, history);
    let cloud = evaluate(&model, settings);
    let summary = summarize_cloud(&cloud, settings);
    State {
        model,
        cloud,
        summary,
    }
}

/// Runs requested so far; failed runs were spent all the same.
fn runs_used(history: &[Round]) -> u32 {
    history
        .iter()
        .map(|r| r.request.points.len() as u32 * r.request.seeds_per_point)
        .sum()
}

fn is_converged(settings: &Settings, s: &PosteriorSummary) -> bool {
    settings
        .parameters
        .iter()
        .zip(&s.sd)
        .all(|(p, sd)| *sd < p.tolerance)
}

/// The round's random stream: ChaCha seeded by the settings, one stream per round.
fn round_rng(settings: &Settings, round: u32) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    rng.set_stream(u64::from(round));
    rng
}

/// What the next step is, as a pure function of the settings and history
/// (`history[r]` is round `r`; the next round is `history.len()`).
///
/// Runs are counted as requested (points × seeds), failed ones included,
/// and no request exceeds the budget left. While more than one round fits,
/// explore rounds keep `confirm_seeds` runs in reserve. With
/// `confirm_seeds == 0` convergence is accepted without a confirmation.
pub fn next_step(settings: &Settings, history: &[Round]) -> Step {
    let round = history.len() as u32;
    let left = settings.budget_runs.saturating_sub(runs_used(history));
    let k = settings.seeds_per_point.max(1);
    let run = |kind, points: Vec<Vec<f64>>, seeds| {
        Step::Run(Request {
            round,
            kind,
            points,
            seeds_per_point: seeds,
        })
    };
    if settings.parameters.is_empty() {
        return nothing_to_calibrate(history);
    }
    if history.is_empty() {
        let n = settings.initial_points.min(left / k) as usize;
        if n == 0 {
            return done(
                settings,
                history,
                analyse(settings, history),
                StopReason::Budget,
                None,
            );
        }
        let b = bounds(settings);
        let design = unit_design(n, b.len(), &mut round_rng(settings, round));
        return run(
            RoundKind::Design,
            design.iter().map(|u| from_unit(u, &b)).collect(),
            k,
        );
    }
    let state = analyse(settings, history);
    if is_converged(settings, &state.summary) {
        let last = &history[history.len() - 1];
        let confirmed = last.request.kind == RoundKind::Confirm && has_values(last);
        if confirmed || settings.confirm_seeds == 0 {
            let point = last.request.points.first().filter(|_| confirmed).cloned();
            return done(settings, history, state, StopReason::Converged, point);
        }
        if settings.confirm_seeds <= left {
            return run(
                RoundKind::Confirm,
                vec![state.summary.mean.clone()],
                settings.confirm_seeds,
            );
        }
        return done(settings, history, state, StopReason::Budget, None);
    }
    // Keep the confirmation's runs in reserve while another round fits.
    let mut n = settings
        .points_per_round
        .min(left.saturating_sub(settings.confirm_seeds) / k);
    if n == 0 {
        n = settings.points_per_round.min(left / k);
    }
    let b = bounds(settings);
    let pts = next_points(&state.model, &state.cloud, settings, n as usize);
    if pts.is_empty() {
        return done(settings, history, state, StopReason::Budget, None);
    }
    run(
        RoundKind::Explore,
        pts.iter().map(|u| from_unit(u, &b)).collect(),
        k,
    )
}

fn nothing_to_calibrate(history: &[Round]) -> Step {
    let posterior = PosteriorSummary {
        mean: vec![],
        sd: vec![],
        correlation: vec![],
        map: vec![],
    };
    Step::Done(Outcome {
        accepted: vec![],
        posterior,
        stop: StopReason::Budget,
        warnings: vec![],
        runs_used: runs_used(history),
    })
}

fn has_values(r: &Round) -> bool {
    r.results
        .iter()
        .any(|p| p.values.iter().any(|v| !v.is_empty()))
}

/// The final outcome; `accepted` defaults to the posterior mean.
fn done(
    settings: &Settings,
    history: &[Round],
    state: State,
    stop: StopReason,
    accepted: Option<Vec<f64>>,
) -> Step {
    let mut warnings = outside_warnings(settings, &state.model);
    warnings.extend(mode_warnings(&state.cloud, settings));
    if let Some(last) = history
        .last()
        .filter(|r| r.request.kind == RoundKind::Confirm)
    {
        warnings.extend(confirmation_warnings(settings, &state.model, last));
    }
    Step::Done(Outcome {
        accepted: accepted.unwrap_or_else(|| state.summary.mean.clone()),
        posterior: state.summary,
        stop,
        warnings,
        runs_used: runs_used(history),
    })
}

fn outside_warnings(settings: &Settings, model: &Model) -> Vec<Warning> {
    let mut out = Vec::new();
    for (tg, td) in settings.targets.iter().zip(&model.data) {
        if td.mean.is_empty() {
            continue;
        }
        let seen_min = td.mean.iter().cloned().fold(f64::INFINITY, f64::min);
        let seen_max = td.mean.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if tg.mean < seen_min || tg.mean > seen_max {
            let (metric, target) = (tg.metric.clone(), tg.mean);
            out.push(Warning::TargetOutsideResponses {
                metric,
                target,
                seen_min,
                seen_max,
            });
        }
    }
    out
}

/// Compares the confirmation round's own runs with each target.
fn confirmation_warnings(settings: &Settings, model: &Model, confirm: &Round) -> Vec<Warning> {
    let mut out = Vec::new();
    for (t, (tg, td)) in settings.targets.iter().zip(&model.data).enumerate() {
        let vals: Vec<f64> = confirm
            .results
            .iter()
            .filter_map(|p| p.values.get(t))
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if vals.is_empty() {
            continue;
        }
        let k = vals.len() as f64;
        let mean = vals.iter().sum::<f64>() / k;
        let s2 = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0);
        // Replicate variance shrunk toward the pool, as for the GP's noise.
        let run_var = posterior::shrunk_variance(k - 1.0, s2, td.pool);
        let combined_se = (run_var / k + tg.sd * tg.sd / f64::from(tg.n.max(1))).sqrt();
        if (mean - tg.mean).abs() > CONFIRM_SIGMAS * combined_se {
            out.push(Warning::ConfirmationDisagrees {
                metric: tg.metric.clone(),
                target: tg.mean,
                simulated: mean,
                combined_se,
                runs: vals.len() as u32,
            });
        }
    }
    out
}

/// A mode must hold this share of the mass to count.
const MODE_MIN_MASS: f64 = 0.10;
/// Two peaks are separate when the valley between them drops below this
/// fraction of the lower peak.
const VALLEY_FRACTION: f64 = 0.5;
/// Histogram bins of the marginals of a sampled (d ≥ 3) posterior.
const MARGINAL_BINS: usize = 25;
/// Binomial smoothing of those histograms, so sampling noise between
/// neighbouring bins is not taken for valleys.
const SMOOTHING: [f64; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

fn find_root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Separated modes of a density `w` on cells linked by `neighbours`:
/// (peak cell, mass), highest peak first; empty unless at least two modes
/// hold enough mass. Cells join in order of decreasing density (a
/// watershed, each region rooted at its peak); where two regions meet at a
/// level below VALLEY_FRACTION of the lower peak, the lower one is a
/// separate mode holding at least the mass it had gathered by then.
fn separated_modes(w: &[f64], neighbours: &dyn Fn(usize) -> Vec<usize>) -> Vec<(usize, f64)> {
    let n = w.len();
    let by_density = |a: &usize, b: &usize| w[*b].total_cmp(&w[*a]).then(a.cmp(b));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(by_density);
    let (mut parent, mut mass) = (vec![usize::MAX; n], vec![0.0; n]);
    let mut found = Vec::new();
    for &i in &order {
        let mut roots = Vec::new();
        for j in neighbours(i) {
            if parent[j] != usize::MAX {
                roots.push(find_root(&mut parent, j));
            }
        }
        roots.sort_by(by_density);
        roots.dedup();
        let main = roots.first().copied().unwrap_or(i);
        for &r in roots.iter().skip(1) {
            if w[i] < VALLEY_FRACTION * w[r] {
                found.push((r, mass[r]));
            } else {
                mass[main] += mass[r];
            }
            parent[r] = main;
        }
        parent[i] = main;
        mass[main] += w[i];
    }
    found.extend((0..n).filter(|&i| parent[i] == i).map(|i| (i, mass[i])));
    let total: f64 = w.iter().sum();
    let mut modes: Vec<(usize, f64)> = found
        .into_iter()
        .filter(|(_, m)| *m >= MODE_MIN_MASS * total)
        .collect();
    modes.sort_by(|a, b| by_density(&a.0, &b.0));
    if modes.len() >= 2 { modes } else { Vec::new() }
}

fn line_neighbours(n: usize) -> impl Fn(usize) -> Vec<usize> {
    move |i| {
        [i.wrapping_sub(1), i + 1]
            .into_iter()
            .filter(|&j| j < n)
            .collect()
    }
}

fn grid_neighbours(n0: usize, n1: usize) -> impl Fn(usize) -> Vec<usize> {
    move |k| {
        let (a, b) = ((k / n1) as isize, (k % n1) as isize);
        let mut out = Vec::new();
        for da in -1..=1isize {
            for db in -1..=1isize {
                let (p, q) = (a + da, b + db);
                if (da, db) != (0, 0) && p >= 0 && q >= 0 && (p as usize) < n0 && (q as usize) < n1
                {
                    out.push(p as usize * n1 + q as usize);
                }
            }
        }
        out
    }
}

/// Marginal masses of parameter `j` on bins (unit coordinates of centres).
fn marginal(c: &Cloud, w: &[f64], j: usize) -> (Vec<f64>, Vec<f64>) {
    let bins = c.shape.as_ref().map_or(MARGINAL_BINS, |s| s[j]);
    let width = (c.hi[j] - c.lo[j]) / bins as f64;
    let centres = (0..bins)
        .map(|i| c.lo[j] + (i as f64 + 0.5) * width)
        .collect();
    let mut m = vec![0.0; bins];
    for (p, wi) in c.pts.iter().zip(w) {
        let b = (((p[j] - c.lo[j]) / width).floor().max(0.0) as usize).min(bins - 1);
        m[b] += wi;
    }
    if c.shape.is_some() {
        return (centres, m);
    }
    // Mass smoothed past either end is dropped, so masses stay lower bounds.
    let smooth = (0..bins)
        .map(|i| {
            let taps = SMOOTHING.iter().enumerate();
            taps.filter_map(|(k, wk)| {
                (i + k)
                    .checked_sub(2)
                    .filter(|&b| b < bins)
                    .map(|b| wk * m[b])
            })
            .sum()
        })
        .collect();
    (centres, smooth)
}

/// SeveralModes per parameter marginal, and SeveralJointModes for d = 2.
fn mode_warnings(c: &Cloud, settings: &Settings) -> Vec<Warning> {
    let b = bounds(settings);
    let w = weights(&c.logw);
    let scale = |j: usize, u: f64| b[j].0 + u * (b[j].1 - b[j].0);
    let mut out = Vec::new();
    for (j, p) in settings.parameters.iter().enumerate() {
        let (centres, m) = marginal(c, &w, j);
        let modes = separated_modes(&m, &line_neighbours(m.len()));
        if !modes.is_empty() {
            out.push(Warning::SeveralModes {
                parameter: p.name.clone(),
                modes: modes.iter().map(|(i, _)| scale(j, centres[*i])).collect(),
                masses: modes.iter().map(|(_, m)| *m).collect(),
            });
        }
    }
    if let Some([n0, n1]) = c.shape.as_deref() {
        let modes = separated_modes(&w, &grid_neighbours(*n0, *n1));
        if !modes.is_empty() {
            out.push(Warning::SeveralJointModes {
                parameters: settings.parameters.iter().map(|p| p.name.clone()).collect(),
                modes: modes
                    .iter()
                    .map(|(i, _)| from_unit(&c.pts[*i], &b))
                    .collect(),
                masses: modes.iter().map(|(_, m)| *m).collect(),
            });
        }
    }
    out
}
