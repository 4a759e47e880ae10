//! `bench models`' figures from its rounds: per model the grain-steps per second (median
//! and range of the rounds) and the stage split per grain-step, the potential against the
//! clump per grain-step (the median of the per-round ratios), and the potential pass's
//! solver counters; as JSON or as text.

use super::compare::median;
use super::models::{ModelRun, Plan};
use crate::dem::potential::PassCounters;
use serde::Serialize;
use std::fmt::Write;

/// The median and range of per-round values, with the rounds.
#[derive(Clone, Debug, Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub rounds: Vec<f64>,
}

impl Spread {
    pub fn of(v: &[f64]) -> Self {
        Self {
            median: median(v),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            rounds: v.to_vec(),
        }
    }
}

/// One stage's time over the rounds: per grain-step and as a share of the step.
#[derive(Clone, Debug, Serialize)]
pub struct Stage {
    pub name: String,
    pub us_per_grain_step: f64,
    pub share: f64,
}

/// The potential pass's counters over the timed steps.
#[derive(Clone, Debug, Serialize)]
pub struct Solver {
    pub slots: u64,
    pub solves: u64,
    pub iterations: u64,
    pub apart: u64,
    pub solves_per_grain_step: f64,
    pub iterations_per_solve: f64,
    pub apart_fraction: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct SettleFigures {
    pub ke_ratio: f64,
    pub max_time_s: f64,
    pub rest_ratio: f64,
    pub rest_max_time_s: f64,
    /// Where the settled packing stands (simulated time and steps since the lattice).
    pub time_s: f64,
    pub steps: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct ModelFigures {
    pub model: String,
    /// The potential particles' solver (`bench models --potential-solver`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub potential_solver: Option<String>,
    pub grain: String,
    pub grains: usize,
    pub settle: SettleFigures,
    pub contacts_per_grain: f64,
    pub candidates_per_grain: f64,
    pub grain_steps_per_s: Spread,
    /// Contact-list rebuilds over the timed steps (none in a packing at rest).
    pub rebuilds: u64,
    /// The step's stages; for the potential particles, `potential` is split into `minimax`
    /// (the solver) and `pp-law` (the rest of the pass: poses, bounding-sphere test, law).
    pub stages: Vec<Stage>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<Solver>,
}

/// One solver's potential-over-clump ratio.
#[derive(Clone, Debug, Serialize)]
pub struct SolverRatio {
    pub potential_solver: String,
    pub over_clump: Spread,
}

#[derive(Clone, Debug, Serialize)]
pub struct ModelsReport {
    pub grains: usize,
    pub threads: usize,
    pub rounds: usize,
    pub steps_per_round: u64,
    pub models: Vec<ModelFigures>,
    /// Potential (the first solver) over clump, wall time per grain-step, per round.
    pub potential_over_clump: Spread,
    /// The same for every solver timed, in the order given.
    pub solvers_over_clump: Vec<SolverRatio>,
    pub notes: Vec<String>,
}

impl ModelsReport {
    pub fn new(plan: &Plan, runs: &[ModelRun]) -> Self {
        let models: Vec<ModelFigures> = runs.iter().map(|r| figures(plan, r)).collect();
        // Cost per grain-step is the inverse rate: clump rate over potential rate.
        let ratio = |pp: &ModelRun| -> Vec<f64> {
            (runs[0].rates.iter().zip(&pp.rates))
                .map(|(clump, pp)| clump / pp)
                .collect()
        };
        let solvers_over_clump: Vec<SolverRatio> = (runs[1..].iter())
            .map(|r| SolverRatio {
                potential_solver: solver_name(r),
                over_clump: Spread::of(&ratio(r)),
            })
            .collect();
        Self {
            grains: plan.grains,
            threads: plan.threads,
            rounds: plan.rounds,
            steps_per_round: plan.steps,
            potential_over_clump: solvers_over_clump[0].over_clump.clone(),
            solvers_over_clump,
            notes: notes(plan, runs),
            models,
        }
    }

    /// The report as text lines.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{} grains each, {} thread(s), {} rounds of {} steps, the models alternating",
            self.grains, self.threads, self.rounds, self.steps_per_round
        );
        let _ = writeln!(
            out,
            "model      grain         contacts/grain  candidates/grain  settled to         rebuilds  grain-steps/s median [min, max]"
        );
        for m in &self.models {
            let r = &m.grain_steps_per_s;
            let _ = writeln!(
                out,
                "{:<9}  {:<12}  {:>14.2}  {:>16.2}  {:>7.3} s {:>7}  {:>8}  {:.3e} [{:.3e}, {:.3e}]",
                m.label(),
                m.grain,
                m.contacts_per_grain,
                m.candidates_per_grain,
                m.settle.time_s,
                m.settle.steps,
                m.rebuilds,
                r.median,
                r.min,
                r.max
            );
        }
        for s in &self.solvers_over_clump {
            let q = &s.over_clump;
            let rounds: Vec<String> = q.rounds.iter().map(|v| format!("{v:.2}")).collect();
            let _ = writeln!(
                out,
                "potential ({})/clump, time per grain-step: {:.2}x (median of the rounds' ratios; range {:.2}-{:.2}; rounds {})",
                s.potential_solver,
                q.median,
                q.min,
                q.max,
                rounds.join(", ")
            );
        }
        for m in &self.models {
            let stages: Vec<String> = (m.stages.iter())
                .filter(|s| s.us_per_grain_step > 0.0)
                .map(|s| {
                    format!(
                        "{} {:.3} us ({:.0}%)",
                        s.name,
                        s.us_per_grain_step,
                        100.0 * s.share
                    )
                })
                .collect();
            let _ = writeln!(
                out,
                "{} step by stage, per grain-step: {}",
                m.label(),
                stages.join(", ")
            );
            if let Some(s) = &m.solver {
                let _ = writeln!(
                    out,
                    "{} solver: {:.2} solves per grain-step ({} of {} slots), {:.2} iterations per solve, {:.1}% of solves with no contact ({} of {})",
                    m.label(),
                    s.solves_per_grain_step,
                    s.solves,
                    s.slots,
                    s.iterations_per_solve,
                    100.0 * s.apart_fraction,
                    s.apart,
                    s.solves
                );
            }
        }
        for n in &self.notes {
            let _ = writeln!(out, "note: {n}");
        }
        out
    }
}

impl ModelFigures {
    /// The model, with its solver for potential particles.
    fn label(&self) -> String {
        match &self.potential_solver {
            Some(s) => format!("{}/{s}", self.model),
            None => self.model.clone(),
        }
    }
}

/// A potential run's solver as its job field names it.
fn solver_name(r: &ModelRun) -> String {
    let s = r.solver.expect("a potential run");
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .expect("a name")
}

fn figures(plan: &Plan, r: &ModelRun) -> ModelFigures {
    let grains = r.world.bodies().len();
    let grain_steps = r.grain_steps(plan.steps).max(1.0);
    let mut split: Vec<(&str, f64)> = Vec::new();
    for &(name, s) in &r.stage_s {
        match r.counters {
            Some(c) if name == "potential" => {
                let solver = solver_seconds(&c, plan.threads).min(s);
                split.extend([("minimax", solver), ("pp-law", s - solver)]);
            }
            // A clump world has no potential pass (its stage is a clock read).
            None if name == "potential" => {}
            _ => split.push((name, s)),
        }
    }
    let total: f64 = split.iter().map(|s| s.1).sum();
    let stages = (split.iter())
        .map(|&(name, s)| Stage {
            name: name.to_string(),
            us_per_grain_step: 1e6 * s / grain_steps,
            share: s / total.max(f64::MIN_POSITIVE),
        })
        .collect();
    let solver = r.counters.map(|c| Solver {
        slots: c.slots,
        solves: c.solves,
        iterations: c.iterations,
        apart: c.apart,
        solves_per_grain_step: c.solves as f64 / grain_steps,
        iterations_per_solve: c.iterations_per_solve(),
        apart_fraction: c.apart_fraction(),
    });
    let grain = crate::scene::grain::Grain::default_of(r.model);
    ModelFigures {
        model: r.model.name().to_string(),
        potential_solver: r.solver.map(|_| solver_name(r)),
        grain: grain.name().to_string(),
        grains,
        settle: SettleFigures {
            ke_ratio: r.settle.ke_ratio,
            max_time_s: r.settle.max_time_s,
            rest_ratio: r.settle.rest_ratio,
            rest_max_time_s: r.settle.rest_max_time_s,
            time_s: r.settled_s,
            steps: r.settled_steps,
        },
        contacts_per_grain: r.contacts_per_grain,
        candidates_per_grain: r.candidates_per_grain,
        grain_steps_per_s: Spread::of(&r.rates),
        rebuilds: r.rebuilds,
        stages,
        solver,
    }
}

/// The solver's share of the pass's wall time: its time summed over the threads, spread
/// evenly over them (exact on one thread).
fn solver_seconds(c: &PassCounters, threads: usize) -> f64 {
    c.solver_time().as_secs_f64() / threads.max(1) as f64
}

/// What the reader must know to read the figures: a packing settled shorter than the other.
fn notes(plan: &Plan, runs: &[ModelRun]) -> Vec<String> {
    let [clump, pp] = [&plan.settle[0], &plan.settle[1]];
    let mut notes = Vec::new();
    if pp.max_time_s < clump.max_time_s || pp.rest_max_time_s < clump.rest_max_time_s {
        notes.push(format!(
            "the potential packing settled shorter than the clump packing (at most {} s damped and {} s undamped, against {} s and {} s): it stands at t = {:.3} s, the clumps at t = {:.3} s",
            pp.max_time_s,
            pp.rest_max_time_s,
            clump.max_time_s,
            clump.rest_max_time_s,
            runs[1].settled_s,
            runs[0].settled_s
        ));
    }
    if plan.threads > 1 {
        notes.push(
            "minimax: the solver's time summed over the threads, divided by their number".into(),
        );
    }
    notes
}
