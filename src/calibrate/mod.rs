//! Calibration: the contact parameters that make the simulation reproduce measured
//! targets, with their uncertainty, from seeded rounds of runs.
//!
//! [`file`] reads and checks a calibration file; [`calibrate`] (in `drive`) runs its
//! rounds as jobs of the campaign named after it, through the local pool or Slurm, and
//! keeps a [`CalibrationRecord`] in the store after each round.
//!
//! The decision logic is pure: [`next_step`] looks at the settings and the rounds run so
//! far and either asks for another round ([`Step::Run`]) or gives the answer
//! ([`Step::Done`]). It is a deterministic function of its inputs, so a calibration that
//! was killed replays its rounds from the stored results and reaches the same requests.
//! Per target metric a Gaussian process is fitted to the point means with each point's
//! own noise ([`gp`]); the posterior over the parameters combines these surrogates with
//! the measured targets under a uniform prior on the bounds; new points are chosen where
//! they are expected to shrink that posterior most.

mod acquisition;
pub mod design;
mod drive;
pub mod file;
pub mod gp;
mod posterior;
pub mod record;
mod rounds;
mod step;

use serde::{Deserialize, Serialize};

pub use drive::{DriveOptions, Driven, calibrate};
pub use file::{CalibrationFile, load, parse};
pub use record::{CalibrationRecord, PointRecord, RoundRecord};
pub use step::next_step;

use posterior::{Model, bounds};
use step::{State, analyse};

/// Points along each response curve.
const CURVE_POINTS: usize = 101;

/// A calibrated simulation parameter.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    /// Lower bound; the prior is uniform on `[lo, hi]`.
    pub lo: f64,
    /// Upper bound, `hi > lo`.
    pub hi: f64,
    /// Converged once the posterior sd of this parameter is below this.
    pub tolerance: f64,
}

/// A measured target for one simulated metric.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Target {
    pub metric: String,
    /// Mean of the measurements.
    pub mean: f64,
    /// Standard deviation of the individual measurements.
    pub sd: f64,
    /// Number of measurements (the target's variance of the mean is sd²/n).
    pub n: u32,
    /// Multiplies this target's log-likelihood (1 = plain Bayes).
    pub weight: f64,
}

/// Everything that fixes a calibration campaign.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Settings {
    pub parameters: Vec<Parameter>,
    pub targets: Vec<Target>,
    /// Replicates (seeds) per point in design and explore rounds.
    pub seeds_per_point: u32,
    /// Points of the round-0 space-filling design.
    pub initial_points: u32,
    /// Points of each explore round.
    pub points_per_round: u32,
    /// Replicates of the confirmation run of the posterior mean.
    pub confirm_seeds: u32,
    /// Total runs (points × seeds, confirmation included) at most.
    pub budget_runs: u32,
    /// Seeds every random choice (the design's scrambling).
    pub seed: u64,
}

#[derive(Serialize, Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoundKind {
    /// Round 0: space-filling design over the bounds.
    Design,
    /// Points chosen to shrink the posterior.
    Explore,
    /// The posterior mean re-run with fresh seeds.
    Confirm,
}

/// A round of runs to do: every point with `seeds_per_point` fresh seeds.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Request {
    /// The round number, equal to the number of rounds before it.
    pub round: u32,
    pub kind: RoundKind,
    /// Points in parameter units, one value per parameter.
    pub points: Vec<Vec<f64>>,
    pub seeds_per_point: u32,
}

/// The runs done at one point.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct PointResult {
    pub x: Vec<f64>,
    /// `values[t]`: the runs' values of target `t` at `x`. Failed runs are
    /// simply absent; a point with no value for a target is ignored for it.
    pub values: Vec<Vec<f64>>,
}

/// A request together with what came back.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Round {
    pub request: Request,
    pub results: Vec<PointResult>,
}

#[derive(Serialize, Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every parameter's sd is under its tolerance, confirmation included.
    Converged,
    /// The budget is spent or cannot hold another useful round.
    Budget,
}

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub enum Warning {
    /// The target mean lies outside every point mean seen for its metric.
    TargetOutsideResponses {
        metric: String,
        target: f64,
        seen_min: f64,
        seen_max: f64,
    },
    /// The marginal posterior of one parameter has separated modes.
    SeveralModes {
        parameter: String,
        /// Mode locations, highest first.
        modes: Vec<f64>,
        /// Posterior mass near each mode (a lower bound), same order.
        masses: Vec<f64>,
    },
    /// The joint posterior (d = 2) has separated modes.
    SeveralJointModes {
        parameters: Vec<String>,
        modes: Vec<Vec<f64>>,
        masses: Vec<f64>,
    },
    /// The confirmation runs' mean differs from the target by more than
    /// three combined standard errors.
    ConfirmationDisagrees {
        metric: String,
        target: f64,
        simulated: f64,
        /// sqrt(se² of the simulated mean + sd²/n of the target).
        combined_se: f64,
        runs: u32,
    },
}

/// Moments of the posterior over the parameters (parameter units).
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct PosteriorSummary {
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
    pub correlation: Vec<Vec<f64>>,
    /// The evaluated point of highest posterior density.
    pub map: Vec<f64>,
}

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The confirmed point when converged, else the posterior mean.
    pub accepted: Vec<f64>,
    pub posterior: PosteriorSummary,
    pub stop: StopReason,
    pub warnings: Vec<Warning>,
    /// Runs requested so far (failed runs count: they were spent).
    pub runs_used: u32,
}

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub enum Step {
    Run(Request),
    Done(Outcome),
}

/// Everything a report or chart needs, from [`summarize`].
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Summary {
    pub parameters: Vec<String>,
    pub metrics: Vec<String>,
    pub rounds: Vec<RoundSummary>,
    /// Surrogate response per target and parameter (final model).
    pub curves: Vec<ResponseCurve>,
    /// The simulated point means per target.
    pub observations: Vec<ObservedPoint>,
    /// The posterior density on a grid, for d = 2 only.
    pub grid: Option<PosteriorGrid>,
    /// Set when [`next_step`] says the campaign is done.
    pub outcome: Option<Outcome>,
}

/// The state after one round.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct RoundSummary {
    pub round: u32,
    pub kind: RoundKind,
    pub points: u32,
    /// Runs requested in this round.
    pub runs: u32,
    /// Runs requested up to and including this round.
    pub runs_total: u32,
    /// Posterior from the rounds up to and including this one.
    pub posterior: PosteriorSummary,
}

/// Surrogate mean and latent sd of `metric` along `parameter`. For d = 1
/// the curve spans the bounds; for d ≥ 2 it is the slice through the
/// posterior mean with the other parameters held at `fixed` (the posterior
/// mean; its entry for `parameter` itself is not used).
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct ResponseCurve {
    pub metric: String,
    pub parameter: String,
    pub fixed: Vec<f64>,
    pub x: Vec<f64>,
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
}

/// One simulated point mean of one target's metric.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct ObservedPoint {
    pub metric: String,
    pub x: Vec<f64>,
    pub mean: f64,
    /// Standard error of the mean (replicate sd shrunk to the pool, /√k).
    pub se: f64,
    pub k: u32,
}

/// Normalised posterior density (sums to 1) on the cell-centred grid the
/// posterior was evaluated on (81 × 81): the bounds, or the box around its
/// support when that is much smaller. `density[i][j]` belongs to `(x[i], y[j])`.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct PosteriorGrid {
    pub x_parameter: String,
    pub y_parameter: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub density: Vec<Vec<f64>>,
}

/// Per-round posteriors, final response curves, point means, the d = 2
/// posterior grid and the outcome when done, for reports and charts.
pub fn summarize(settings: &Settings, history: &[Round]) -> Summary {
    let outcome = match next_step(settings, history) {
        Step::Done(o) => Some(o),
        Step::Run(_) => None,
    };
    if settings.parameters.is_empty() {
        let metrics = settings.targets.iter().map(|t| t.metric.clone()).collect();
        let (rounds, curves, observations) = (vec![], vec![], vec![]);
        return Summary {
            parameters: vec![],
            metrics,
            rounds,
            curves,
            observations,
            grid: None,
            outcome,
        };
    }
    let mut rounds = Vec::new();
    let mut runs_total = 0;
    for (r, round) in history.iter().enumerate() {
        let runs = round.request.points.len() as u32 * round.request.seeds_per_point;
        runs_total += runs;
        rounds.push(RoundSummary {
            round: r as u32,
            kind: round.request.kind,
            points: round.request.points.len() as u32,
            runs,
            runs_total,
            posterior: analyse(settings, &history[..=r]).summary,
        });
    }
    let state = analyse(settings, history);
    Summary {
        parameters: settings.parameters.iter().map(|p| p.name.clone()).collect(),
        metrics: settings.targets.iter().map(|t| t.metric.clone()).collect(),
        rounds,
        curves: curves(settings, &state),
        observations: observations(settings, &state.model),
        grid: chart_grid(settings, &state),
        outcome,
    }
}

fn curves(settings: &Settings, state: &State) -> Vec<ResponseCurve> {
    let b = bounds(settings);
    let fixed_u = design::to_unit(&state.summary.mean, &b);
    let mut out = Vec::new();
    for (tg, gp) in settings.targets.iter().zip(&state.model.gps) {
        let Some(gp) = gp else { continue };
        for (j, p) in settings.parameters.iter().enumerate() {
            let grid: Vec<f64> = (0..CURVE_POINTS)
                .map(|i| i as f64 / (CURVE_POINTS - 1) as f64)
                .collect();
            let pts: Vec<Vec<f64>> = grid
                .iter()
                .map(|v| {
                    let mut u = fixed_u.clone();
                    u[j] = *v;
                    u
                })
                .collect();
            let (mean, var) = gp.predict(&pts);
            out.push(ResponseCurve {
                metric: tg.metric.clone(),
                parameter: p.name.clone(),
                fixed: state.summary.mean.clone(),
                x: grid.iter().map(|v| p.lo + v * (p.hi - p.lo)).collect(),
                mean,
                sd: var.iter().map(|v| v.sqrt()).collect(),
            });
        }
    }
    out
}

fn observations(settings: &Settings, model: &Model) -> Vec<ObservedPoint> {
    let mut out = Vec::new();
    for (tg, td) in settings.targets.iter().zip(&model.data) {
        for i in 0..td.mean.len() {
            out.push(ObservedPoint {
                metric: tg.metric.clone(),
                x: td.x[i].clone(),
                mean: td.mean[i],
                se: td.var_mean[i].sqrt(),
                k: td.k[i],
            });
        }
    }
    out
}

fn chart_grid(settings: &Settings, state: &State) -> Option<PosteriorGrid> {
    let [px, py] = settings.parameters.as_slice() else {
        return None;
    };
    let cloud = &state.cloud;
    let n = cloud.shape.as_ref()?[0];
    let w = posterior::weights(&cloud.logw);
    let axis = |j: usize, p: &Parameter| {
        let (lo, hi) = (cloud.lo[j], cloud.hi[j]);
        let u = (0..n).map(move |i| lo + (i as f64 + 0.5) * (hi - lo) / n as f64);
        u.map(|v| p.lo + v * (p.hi - p.lo)).collect()
    };
    Some(PosteriorGrid {
        x_parameter: px.name.clone(),
        y_parameter: py.name.clone(),
        x: axis(0, px),
        y: axis(1, py),
        density: w.chunks(n).map(|c| c.to_vec()).collect(),
    })
}
