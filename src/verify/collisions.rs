//! Binary collisions against the analytic linear spring–dashpot (docs/physics.md#contact-law).

use super::CaseResult;
use super::fixtures::{KN, head_on};
use crate::dem::{DampingRecipe, damping_for_restitution, restitution_of_damping};
use std::f64::consts::PI;

const FINE: f64 = 0.01;
const DEFAULT_FRACTION: f64 = 0.3;
/// Contact-onset positions within a step, for the figures at the default time step.
const PHASES: [f64; 10] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

pub fn restitution_exact() -> CaseResult {
    let mut worst = (0.0, 0.0, 0.0, 0.0);
    for e in [0.3, 0.5, 0.8, 0.95] {
        for v in [0.01, 0.1, 1.0] {
            let c = head_on(e, DampingRecipe::Exact, v, FINE, 0.5);
            let err = (c.restitution - e).abs() / e;
            if err >= worst.0 {
                worst = (err, e, v, c.restitution);
            }
        }
    }
    let mut coarse_worst: f64 = 0.0;
    for e in [0.3, 0.5, 0.8, 0.95] {
        let mean = PHASES
            .iter()
            .map(|&ph| {
                (head_on(e, DampingRecipe::Exact, 0.1, DEFAULT_FRACTION, ph).restitution - e).abs()
                    / e
            })
            .sum::<f64>()
            / PHASES.len() as f64;
        coarse_worst = coarse_worst.max(mean);
    }
    CaseResult::relative(
        "restitution-exact",
        worst.1,
        worst.3,
        1e-2,
        format!(
            "worst of e_n in {{0.3, 0.5, 0.8, 0.95}} x v in {{0.01, 0.1, 1}} m/s at dt = t_ref/100: \
             e_n {} at {} m/s, relative error {:.2e}; reported, not tested: at dt = 0.3 t_ref the \
             error averaged over contact-onset positions is up to {:.2}%",
            worst.1,
            worst.2,
            worst.0,
            100.0 * coarse_worst
        ),
    )
}

pub fn restitution_ratio() -> CaseResult {
    let e = 0.8;
    let b = damping_for_restitution(e, DampingRecipe::Ratio);
    let predicted = restitution_of_damping(b);
    let c = head_on(e, DampingRecipe::Ratio, 0.1, FINE, 0.5);
    CaseResult::relative(
        "restitution-ratio",
        predicted,
        c.restitution,
        1e-2,
        format!(
            "damping-ratio recipe for e_n = {e}: beta_n = {b:.4}; a dashpot cut at zero force gives \
             back the Schwager-Poschel restitution of that damping, not e_n itself"
        ),
    )
}

pub fn contact_duration() -> CaseResult {
    let c = head_on(1.0, DampingRecipe::Exact, 0.1, FINE, 0.5);
    let expected = PI * (c.m_eff / KN).sqrt();
    CaseResult::relative(
        "contact-duration",
        expected,
        c.duration,
        1e-2,
        format!(
            "undamped collision time, s, pi sqrt(m_eff/K_n) at dt = t_ref/100 (t_ref = {:.3e} s)",
            c.t_ref
        ),
    )
}

pub fn elastic_energy() -> CaseResult {
    let c = head_on(1.0, DampingRecipe::Exact, 0.1, FINE, 0.5);
    let coarse = PHASES
        .iter()
        .map(|&ph| {
            (head_on(1.0, DampingRecipe::Exact, 0.1, DEFAULT_FRACTION, ph).energy_ratio - 1.0).abs()
        })
        .sum::<f64>()
        / PHASES.len() as f64;
    let measured = (c.energy_ratio - 1.0).abs();
    CaseResult {
        case: "elastic-energy".into(),
        expected: 0.0,
        measured,
        tolerance: 1e-3,
        pass: measured <= 1e-3,
        detail: format!(
            "|KE_after/KE_before - 1| (absolute) of an undamped frictionless collision at dt = t_ref/100; \
             reported, not tested: {coarse:.2e} at dt = 0.3 t_ref averaged over contact-onset positions"
        ),
    }
}
