//! Runs a calibration: asks the decision logic for the next round, runs that round's jobs
//! as jobs of the campaign named after the calibration, feeds their results back, and
//! stops at the answer; then runs the accepted point on fresh seeds (the validation).
//!
//! Nothing but the file and the stored results decides a round, so after a kill the
//! calibration replays its rounds from the store (finding their jobs done) and goes on
//! where it stopped, to the same answer as a run that was never stopped.

use super::file::CalibrationFile;
use super::record::{CalibrationRecord, PointRecord, RoundRecord};
use super::rounds::{as_campaign, round_jobs, rounded};
use super::{PointResult, Request, Round, Step, next_step, summarize};
use crate::campaign::{Executor, ExpandedJob, Outcome, execute};
use crate::store::{JobRow, Store};
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;

pub struct DriveOptions {
    pub db: PathBuf,
    pub executor: Executor,
    /// How often a Slurm calibration looks for its round's results.
    pub poll: Duration,
}

pub enum Driven {
    Done(Box<CalibrationRecord>),
    /// Ctrl-C: the round's finished runs are stored; `calibrate` again goes on.
    Interrupted,
}

/// Runs (or goes on with) calibration `cal` until it has its answer and validation.
pub fn calibrate(cal: &CalibrationFile, opts: &DriveOptions) -> anyhow::Result<Driven> {
    let mut history: Vec<Round> = Vec::new();
    let mut rounds: Vec<RoundRecord> = Vec::new();
    let mut jobs: Vec<ExpandedJob> = Vec::new();
    let mut next_seed = cal.first_job_seed;
    let outcome = loop {
        let request = match next_step(&cal.settings, &history) {
            Step::Done(outcome) => break outcome,
            Step::Run(request) => request,
        };
        let points: Vec<Vec<f64>> = request.points.iter().map(|p| rounded(cal, p)).collect();
        let seeds: Vec<u64> = (next_seed..next_seed + u64::from(request.seeds_per_point)).collect();
        next_seed += seeds.len() as u64;
        let round_jobs = round_jobs(cal, history.len(), &points, &seeds)?;
        jobs.extend(round_jobs.iter().cloned());
        let Some(rows) = run_round(cal, &jobs, &round_jobs, opts)? else {
            return Ok(Driven::Interrupted);
        };
        let record = round_record(cal, &request, &points, &seeds, &round_jobs, &rows);
        history.push(Round {
            request: Request { points, ..request },
            results: record
                .points
                .iter()
                .map(|p| PointResult {
                    x: p.x.clone(),
                    values: p.values.clone(),
                })
                .collect(),
        });
        rounds.push(record);
        let saved = save(cal, opts, &history, &rounds, None)?;
        eprintln!("{}", round_line(&saved));
    };
    let validation = if cal.validation_seeds > 0 {
        let seeds: Vec<u64> = (next_seed..next_seed + u64::from(cal.validation_seeds)).collect();
        let point = rounded(cal, &outcome.accepted);
        let vjobs = round_jobs(cal, history.len(), std::slice::from_ref(&point), &seeds)?;
        jobs.extend(vjobs.iter().cloned());
        save(cal, opts, &history, &rounds, None)?;
        let Some(rows) = run_round(cal, &jobs, &vjobs, opts)? else {
            return Ok(Driven::Interrupted);
        };
        Some(point_record(cal, &point, &seeds, &vjobs, &rows))
    } else {
        None
    };
    let record = save(cal, opts, &history, &rounds, validation)?;
    Ok(Driven::Done(Box::new(record)))
}

/// Registers every run so far and has the round's runs done; `None` when interrupted.
/// Returns the campaign's job rows by key.
fn run_round(
    cal: &CalibrationFile,
    all: &[ExpandedJob],
    round: &[ExpandedJob],
    opts: &DriveOptions,
) -> anyhow::Result<Option<HashMap<String, JobRow>>> {
    let mut store = Store::open(&opts.db)?;
    let campaign = as_campaign(cal, all);
    store.register(&campaign.registration(), &cal.file)?;
    let rows = rows_by_key(&store, &cal.name)?;
    if has_outcomes(round, &rows) {
        return Ok(Some(rows));
    }
    drop(store);
    loop {
        match execute(&opts.executor, &opts.db, Some(&cal.name))? {
            Outcome::Local(s) if s.interrupted => return Ok(None),
            Outcome::Local(_) => {}
            Outcome::Slurm(dispatches) => {
                for d in &dispatches {
                    if let Some(s) = &d.submitted {
                        eprintln!(
                            "calibration {}: Slurm array {} ({} jobs)",
                            cal.name, s.array_id, s.jobs
                        );
                    }
                }
            }
        }
        let store = Store::open(&opts.db)?;
        let rows = rows_by_key(&store, &cal.name)?;
        if has_outcomes(round, &rows) {
            return Ok(Some(rows));
        }
        match opts.executor {
            Executor::Slurm(_) => std::thread::sleep(opts.poll),
            Executor::Local { .. } => {
                let stuck: Vec<&str> = round
                    .iter()
                    .filter_map(|j| rows.get(&j.key).map(|r| (j, r)))
                    .filter(|(_, r)| !outcome_state(&r.state))
                    .map(|(_, r)| r.state.as_str())
                    .collect();
                anyhow::bail!(
                    "calibration {}: {} job(s) of this round could not run ({}): `aor-campaign resume --campaign {} --retry-cancelled`, then calibrate again",
                    cal.name,
                    stuck.len(),
                    stuck.join(", "),
                    cal.name
                );
            }
        }
    }
}

fn rows_by_key(store: &Store, name: &str) -> anyhow::Result<HashMap<String, JobRow>> {
    Ok(store
        .job_rows(Some(name))?
        .into_iter()
        .map(|r| (r.key.clone(), r))
        .collect())
}

fn outcome_state(state: &str) -> bool {
    matches!(state, "done" | "failed")
}

fn has_outcomes(round: &[ExpandedJob], rows: &HashMap<String, JobRow>) -> bool {
    round
        .iter()
        .all(|j| rows.get(&j.key).is_some_and(|r| outcome_state(&r.state)))
}

fn round_record(
    cal: &CalibrationFile,
    request: &Request,
    points: &[Vec<f64>],
    seeds: &[u64],
    jobs: &[ExpandedJob],
    rows: &HashMap<String, JobRow>,
) -> RoundRecord {
    RoundRecord {
        round: request.round,
        kind: request.kind,
        points: points
            .iter()
            .zip(jobs.chunks(seeds.len()))
            .map(|(x, jobs)| point_record(cal, x, seeds, jobs, rows))
            .collect(),
    }
}

/// A point's values: each target's metric over the point's settled runs.
fn point_record(
    cal: &CalibrationFile,
    x: &[f64],
    seeds: &[u64],
    jobs: &[ExpandedJob],
    rows: &HashMap<String, JobRow>,
) -> PointRecord {
    let targets = &cal.settings.targets;
    let mut values = vec![Vec::new(); targets.len()];
    let mut excluded = 0;
    for job in jobs {
        let result = rows
            .get(&job.key)
            .filter(|r| r.settled())
            .map(|r| &r.result);
        let Some(result) = result else {
            excluded += 1;
            continue;
        };
        for (t, target) in targets.iter().enumerate() {
            if let Some(v) = result.get(&target.metric).and_then(|v| v.as_f64()) {
                values[t].push(v);
            }
        }
    }
    PointRecord {
        x: x.to_vec(),
        seeds: seeds.to_vec(),
        keys: jobs.iter().map(|j| j.key.clone()).collect(),
        values,
        excluded,
    }
}

fn save(
    cal: &CalibrationFile,
    opts: &DriveOptions,
    history: &[Round],
    rounds: &[RoundRecord],
    validation: Option<PointRecord>,
) -> anyhow::Result<CalibrationRecord> {
    let record = CalibrationRecord {
        name: cal.name.clone(),
        file: cal.file.clone(),
        parameters: cal.settings.parameters.clone(),
        targets: cal.settings.targets.clone(),
        rounds: rounds.to_vec(),
        summary: summarize(&cal.settings, history),
        validation,
        validation_seeds: cal.validation_seeds,
        file_warnings: cal.warnings.clone(),
    };
    let mut store = Store::open(&opts.db)?;
    store.save_calibration(
        &cal.name,
        &cal.file,
        &cal.content,
        record.is_done(),
        &serde_json::to_string(&record)?,
    )?;
    Ok(record)
}

/// One line per round on stderr: what ran and where the posterior stands.
fn round_line(record: &CalibrationRecord) -> String {
    let (Some(r), Some(s)) = (record.rounds.last(), record.summary.rounds.last()) else {
        return String::new();
    };
    let runs: usize = r.points.iter().map(|p| p.keys.len()).sum();
    let posterior: Vec<String> = record
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            format!(
                "{} {:.3} ± {:.3} (tolerance {})",
                p.name, s.posterior.mean[i], s.posterior.sd[i], p.tolerance
            )
        })
        .collect();
    format!(
        "calibration {}: round {} ({:?}): {} point(s), {runs} run(s), {} in all; posterior {}",
        record.name,
        r.round,
        r.kind,
        r.points.len(),
        record.runs(),
        posterior.join(", ")
    )
}
