//! Running a smoke check: each group's generation on a thread of its own (one-thread rayon
//! pools, as the campaign workers run jobs), the groups shared out over `workers` threads,
//! and what each ended in against what it is built to do.

use super::groups::{Expect, SmokeGroup};
use crate::scene::generation::GenerationError;
use crate::scene::{GenerationStart, Silent, generate};
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// How a group's generation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ending {
    Settled,
    NotSettled,
    Unstable,
    /// No cloud could be placed, or the run failed otherwise.
    Failed,
}

/// One group's generation.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub group: SmokeGroup,
    pub ending: Ending,
    /// Whether the ending is what the group is built to do.
    pub as_built: bool,
    pub steps: u64,
    pub sim_time_s: f64,
    pub wall_s: f64,
    /// The largest overlap of the generation and the run's limit, fractions of the smaller
    /// radius.
    pub peak_overlap: f64,
    pub overlap_limit: f64,
    pub energy_error: f64,
    /// Why an unsettled or unstable run stopped.
    pub reason: Option<String>,
}

/// Generates every group, `workers` at a time, the dearest first, calling `done` as each
/// finishes; returns the outcomes in the groups' order.
pub fn run_groups(
    groups: &[SmokeGroup],
    workers: usize,
    done: &(dyn Fn(&Outcome) + Sync),
) -> Result<Vec<Outcome>, String> {
    // The dearest first, so that the last to finish is a short one.
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by(|&a, &b| groups[b].cost().total_cmp(&groups[a].cost()));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; groups.len()]);
    std::thread::scope(|s| -> Result<(), String> {
        let mut handles = Vec::new();
        for _ in 0..workers.clamp(1, groups.len().max(1)) {
            let pool = crate::campaign::run_one::single_thread_pool()?;
            let (next, results, order) = (&next, &results, &order);
            handles.push(s.spawn(move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = order.get(k) else { break };
                    let group = &groups[i];
                    let outcome = pool.install(|| generate_group(group));
                    done(&outcome);
                    results.lock().expect("no worker panics holding it")[i] = Some(outcome);
                }
            }));
        }
        for h in handles {
            h.join()
                .map_err(|_| "a smoke worker panicked".to_string())?;
        }
        Ok(())
    })?;
    Ok(results
        .into_inner()
        .expect("every worker joined")
        .into_iter()
        .map(|o| o.expect("every group ran"))
        .collect())
}

fn generate_group(group: &SmokeGroup) -> Outcome {
    let spec = crate::run::generation_spec(&group.job);
    let started = Instant::now();
    let result = generate(&spec, GenerationStart::Fresh, &mut Silent);
    let wall_s = started.elapsed().as_secs_f64();
    let mut o = Outcome {
        group: group.clone(),
        ending: Ending::Failed,
        as_built: false,
        steps: 0,
        sim_time_s: 0.0,
        wall_s,
        peak_overlap: 0.0,
        overlap_limit: group.job.overlap_limit(),
        energy_error: 0.0,
        reason: None,
    };
    match result {
        Ok(sample) => {
            let s = sample.settle;
            o.ending = Ending::Settled;
            (o.steps, o.sim_time_s) = (s.steps, s.sim_time_s);
            (o.peak_overlap, o.energy_error) = (s.peak_overlap, s.energy_error);
        }
        Err(
            ref e @ GenerationError::NotSettled {
                steps,
                peak_overlap,
                energy_error,
                ..
            },
        ) => {
            o.ending = Ending::NotSettled;
            (o.steps, o.peak_overlap, o.energy_error) = (steps, peak_overlap, energy_error);
            o.sim_time_s = steps as f64 * spec.dt;
            o.reason = Some(e.to_string());
        }
        Err(GenerationError::Unstable(u)) => {
            o.ending = Ending::Unstable;
            (o.steps, o.peak_overlap, o.energy_error) = (u.step, u.peak_overlap, u.energy_error);
            o.sim_time_s = u.step as f64 * spec.dt;
            o.reason = Some(u.reason);
        }
        Err(e) => o.reason = Some(e.to_string()),
    }
    o.as_built = match group.expect {
        Expect::Settles => o.ending == Ending::Settled,
        Expect::FailsToSettle => {
            let energy_check = group.job.stability.energy_growth_tolerance.is_some();
            o.ending == Ending::Unstable || (!energy_check && o.ending == Ending::NotSettled)
        }
    };
    o
}
