//! What a campaign will cost before it runs (docs/performance.md#what-a-campaign-costs):
//! each group's simulated time per phase, its steps at its time step, and the core-hours
//! those steps take at this machine's measured rates; then the campaign's wall time on N
//! workers.

pub mod inputs;
pub mod phases;
pub mod rates;

pub use inputs::{RateBook, from_campaign, from_rows, group_label, priced};
pub use phases::PhaseTimes;
pub use rates::{CostKind, RateSource, Rates, StoredCost, calibrated};

use crate::run::{Job, Model};
use crate::scene::DeviceKind;
use serde::Serialize;
use std::collections::{BTreeMap, HashSet};

/// One job to estimate.
#[derive(Clone, Debug)]
pub struct PlanJob {
    /// The varied parameters, seed left out: jobs with the same label form a group.
    pub group: String,
    /// The filled job.
    pub job: Job,
    /// Jobs with the same sample key share one generation (the sample cache's key).
    pub sample_key: String,
    /// Its sample is in the cache already: no generation.
    pub sample_cached: bool,
    /// It has a stored outcome (done or failed).
    pub finished: bool,
}

/// Whether a group's simulated times come from the model or from its stored runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimesSource {
    Model,
    StoredRuns,
}

/// The estimate of one group of jobs (alike but for the seed).
#[derive(Clone, Debug, Serialize)]
pub struct GroupPlan {
    pub group: String,
    pub jobs: usize,
    pub jobs_left: usize,
    pub device: DeviceKind,
    pub model: Model,
    /// The potential particles' contact solver (absent for clumps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub potential_solver: Option<crate::dem::potential::Solver>,
    pub grains: usize,
    pub spheres: usize,
    pub dt_s: f64,
    pub times: PhaseTimes,
    pub times_source: TimesSource,
    pub steps_generation: f64,
    pub steps_collapse: f64,
    /// Samples this group still has to generate.
    pub generations_left: usize,
    /// Wall seconds of one run, on one core, generation included.
    pub run_s: f64,
    pub core_hours: f64,
    pub core_hours_left: f64,
    pub rates: Rates,
}

/// The estimate of a campaign.
#[derive(Clone, Debug, Serialize)]
pub struct CampaignPlan {
    pub jobs: usize,
    pub jobs_left: usize,
    pub core_hours: f64,
    pub core_hours_left: f64,
    pub workers: usize,
    /// Wall time of the jobs left on `workers` local workers, s.
    pub wall_s: f64,
    /// Slurm: array tasks, and the wall time of the jobs left on that many nodes' cores.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slurm_tasks: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slurm_wall_s: Option<f64>,
    pub groups: Vec<GroupPlan>,
}

/// Estimates `jobs`. `stored` holds the stored runs' costs by group label; `rates` gives the
/// rates of a device, model and potential solver (the campaign's own where it has runs,
/// else calibrated).
pub fn plan(
    jobs: &[PlanJob],
    stored: &BTreeMap<String, Vec<StoredCost>>,
    rates: &mut dyn FnMut(CostKind) -> Result<Rates, String>,
    workers: usize,
    slurm_tasks: Option<usize>,
) -> Result<CampaignPlan, String> {
    let mut groups = Vec::new();
    // Cost of each job left, for the wall time on N workers.
    let mut left_costs: Vec<f64> = Vec::new();
    let mut generated = Generated::default();
    for (name, members) in groups_in_order(jobs) {
        let runs = stored.get(name).map(Vec::as_slice).unwrap_or(&[]);
        let group = group_plan(name, &members, runs, rates, &mut generated, &mut left_costs)?;
        groups.push(group);
    }
    let workers = workers.max(1);
    Ok(CampaignPlan {
        jobs: jobs.len(),
        jobs_left: left_costs.len(),
        core_hours: groups.iter().map(|g| g.core_hours).sum(),
        core_hours_left: groups.iter().map(|g| g.core_hours_left).sum(),
        workers,
        wall_s: makespan(&left_costs, workers),
        slurm_tasks,
        slurm_wall_s: slurm_tasks.map(|k| makespan(&left_costs, k.max(1))),
        groups,
    })
}

/// The jobs by group, the groups in the order of their first job.
fn groups_in_order(jobs: &[PlanJob]) -> Vec<(&str, Vec<&PlanJob>)> {
    let mut order: Vec<&str> = Vec::new();
    let mut by_group: BTreeMap<&str, Vec<&PlanJob>> = BTreeMap::new();
    for j in jobs {
        if !by_group.contains_key(j.group.as_str()) {
            order.push(&j.group);
        }
        by_group.entry(&j.group).or_default().push(j);
    }
    order
        .into_iter()
        .map(|name| (name, by_group.remove(name).unwrap_or_default()))
        .collect()
}

/// Samples generated so far, by the jobs left and by all jobs.
#[derive(Default)]
struct Generated<'a> {
    left: HashSet<&'a str>,
    all: HashSet<&'a str>,
}

/// One group's plan from its first job, its stored runs (or the model's times) and the
/// rates; adds the cost of each of its jobs left to `left_costs`.
fn group_plan<'a>(
    name: &str,
    members: &[&'a PlanJob],
    runs: &[StoredCost],
    rates: &mut dyn FnMut(CostKind) -> Result<Rates, String>,
    generated: &mut Generated<'a>,
    left_costs: &mut Vec<f64>,
) -> Result<GroupPlan, String> {
    let job = &members[0].job;
    let (dt, _) = job.time_step();
    let grains = job.n_part();
    let mix = job.mix();
    let spheres: usize = (mix.counts(grains).iter().zip(mix.classes()))
        .map(|(n, c)| n * c.grain.template().members.len())
        .sum();
    let (times, times_source) = match mean_times(runs) {
        Some(t) => (t, TimesSource::StoredRuns),
        None => (PhaseTimes::model(job), TimesSource::Model),
    };
    let kind = CostKind::of(job);
    let r = rates(kind)?;
    let steps_generation = (times.generation_s / dt).ceil();
    let steps_collapse = (times.collapse_s() / dt).ceil();
    let generation_s = steps_generation * grains as f64 * r.generation_s_per_grain_step;
    let rest_s = steps_collapse * grains as f64 * r.collapse_s_per_grain_step
        + grains as f64 * r.measure_s_per_grain;
    let mut core_s = 0.0;
    let mut core_s_left = 0.0;
    let mut generations_left = 0;
    for m in members {
        // A sample is generated once per sample key, unless the cache already holds it.
        let generates_all = generated.all.insert(&m.sample_key);
        core_s += rest_s + if generates_all { generation_s } else { 0.0 };
        if !m.finished {
            let generates = !m.sample_cached && generated.left.insert(&m.sample_key);
            let cost = rest_s + if generates { generation_s } else { 0.0 };
            generations_left += usize::from(generates);
            core_s_left += cost;
            left_costs.push(cost);
        }
    }
    Ok(GroupPlan {
        group: name.to_string(),
        jobs: members.len(),
        jobs_left: members.iter().filter(|m| !m.finished).count(),
        device: job.device,
        model: job.model,
        potential_solver: (job.model == Model::Potential).then_some(kind.solver),
        grains,
        spheres,
        dt_s: dt,
        times,
        times_source,
        steps_generation,
        steps_collapse,
        generations_left,
        run_s: generation_s + rest_s,
        core_hours: core_s / 3600.0,
        core_hours_left: core_s_left / 3600.0,
        rates: r,
    })
}

/// The mean simulated times of a group's stored runs (a run that read its sample from the
/// cache records the generation that made it).
fn mean_times(runs: &[StoredCost]) -> Option<PhaseTimes> {
    if runs.is_empty() {
        return None;
    }
    let n = runs.len() as f64;
    Some(PhaseTimes {
        generation_s: runs.iter().map(|r| r.sim_time_generation_s).sum::<f64>() / n,
        // The stored collapse time holds the wall's travel and the repose together.
        wall_travel_s: 0.0,
        repose_s: runs.iter().map(|r| r.sim_time_collapse_s).sum::<f64>() / n,
    })
}

/// Wall time of independent jobs on `workers` workers that each take the next job in the
/// campaign's order when free, as the pool and a Slurm array do.
pub fn makespan(costs: &[f64], workers: usize) -> f64 {
    let mut load = vec![0.0_f64; workers.max(1)];
    for &c in costs {
        let least = load
            .iter_mut()
            .min_by(|a, b| a.total_cmp(b))
            .expect("at least one worker");
        *least += c;
    }
    load.into_iter().fold(0.0, f64::max)
}

/// Seconds, minutes or hours, whichever reads best.
pub fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn makespan_balances_jobs_over_workers() {
        assert_eq!(makespan(&[], 2), 0.0);
        assert_eq!(makespan(&[3.0, 3.0, 2.0, 2.0, 2.0], 2), 7.0);
        assert_eq!(makespan(&[1.0, 1.0, 4.0], 2), 5.0);
        assert_eq!(makespan(&[10.0, 1.0, 1.0], 4), 10.0);
        assert_eq!(makespan(&[1.0; 8], 1), 8.0);
    }

    fn plan_job(group: &str, seed: u64, sample: &str, finished: bool) -> PlanJob {
        let text = format!(
            r#"{{"device": "axisymmetric", "n_part": 300, "wall_speed_factor": 10, "seed": {seed}}}"#
        );
        PlanJob {
            group: group.into(),
            job: Job::from_json(&text).unwrap().filled().unwrap().0,
            sample_key: sample.into(),
            sample_cached: false,
            finished,
        }
    }

    #[test]
    fn shared_samples_are_generated_once_and_finished_jobs_cost_nothing_left() {
        let fixed = Rates {
            generation_s_per_grain_step: 1e-6,
            collapse_s_per_grain_step: 2e-6,
            measure_s_per_grain: 0.0,
            source: RateSource::Calibration,
            runs: 1,
        };
        let jobs = vec![
            plan_job("a", 1, "s1", false),
            plan_job("a", 2, "s1", false),
            plan_job("a", 3, "s3", true),
        ];
        let p = plan(&jobs, &BTreeMap::new(), &mut |_| Ok(fixed), 2, Some(3)).unwrap();
        let g = &p.groups[0];
        assert_eq!((g.jobs, g.jobs_left, g.generations_left), (3, 2, 1));
        let gen_s = g.steps_generation * 300.0 * 1e-6;
        let col_s = g.steps_collapse * 300.0 * 2e-6;
        assert!((g.run_s - gen_s - col_s).abs() < 1e-9);
        assert!((p.core_hours_left * 3600.0 - (gen_s + 2.0 * col_s)).abs() < 1e-6);
        assert!((p.wall_s - (gen_s + col_s)).abs() < 1e-6, "{}", p.wall_s);
        // The steps follow the model's times at the job's step.
        assert!((g.steps_collapse - (g.times.collapse_s() / g.dt_s).ceil()).abs() < 1e-9);
        assert_eq!(g.times_source, TimesSource::Model);
    }

    /// A potential-particle group priced at its own solver's rates: the interior-point
    /// group at the rates asked for its kind, the Newton group at Newton's.
    #[test]
    fn each_potential_solver_is_priced_at_its_own_rates() {
        let job = |solver: &str| {
            let text = format!(
                r#"{{"device": "plane-strain", "model": "potential", "n_part": 40, "potential_solver": "{solver}"}}"#
            );
            Job::from_json(&text).unwrap().filled().unwrap().0
        };
        let entry = |group: &str, solver: &str| PlanJob {
            group: group.into(),
            job: job(solver),
            sample_key: group.into(),
            sample_cached: false,
            finished: false,
        };
        let jobs = vec![entry("n", "newton"), entry("ip", "interior-point")];
        let rate = |per_step: f64| Rates {
            generation_s_per_grain_step: per_step,
            collapse_s_per_grain_step: per_step,
            measure_s_per_grain: 0.0,
            source: RateSource::Calibration,
            runs: 1,
        };
        let mut asked = Vec::new();
        let p = plan(
            &jobs,
            &BTreeMap::new(),
            &mut |k| {
                asked.push(k);
                Ok(rate(match k.solver {
                    crate::dem::potential::Solver::Newton => 1e-6,
                    crate::dem::potential::Solver::InteriorPoint => 5e-6,
                }))
            },
            1,
            None,
        )
        .unwrap();
        let (n, ip) = (&p.groups[0], &p.groups[1]);
        assert!(
            (ip.run_s / n.run_s - 5.0).abs() < 1e-9,
            "{} {}",
            ip.run_s,
            n.run_s
        );
        assert_eq!(
            asked.iter().map(|k| k.label()).collect::<Vec<_>>(),
            [
                "PlaneStrain Potential",
                "PlaneStrain Potential (interior-point)"
            ]
        );
        let clump = CostKind::of(&Job::from_json(r#"{"device": "plane-strain"}"#).unwrap());
        assert_eq!(clump.label(), "PlaneStrain Clump");
    }
}
