//! The generation phase: the settled sample from the cache, or generated (from the start
//! or from a checkpoint) and then cached.

use super::job::{ContactSpec, Job, Model};
use super::progress::{RunContext, RunObserver};
use super::result::RunResult;
use super::{RunError, RunOptions, interrupted};
use crate::dem::potential::Solver as PotentialSolver;
use crate::scene::generation::GenerationError;
use crate::scene::{
    DeviceGeometry, DeviceKind, GenerationSpec, GenerationStart, GrainSpec, RunStatus, Sample,
    SizeSpec, StabilityChecks, cache, generate,
};
use serde::Serialize;
use std::time::Instant;

/// Everything that determines a generated sample: the sample cache's key.
#[derive(Serialize)]
struct GenerationKey<'a> {
    format: u32,
    device: DeviceKind,
    model: Model,
    /// The job's own grain (left out for the model's default, so older keys stand).
    #[serde(skip_serializing_if = "Option::is_none")]
    grain: Option<&'a GrainSpec>,
    /// The size distribution (left out for one size).
    #[serde(skip_serializing_if = "Option::is_none")]
    sizes: Option<&'a SizeSpec>,
    geometry: &'a DeviceGeometry,
    n_part: usize,
    rho: f64,
    dt: f64,
    contact: &'a ContactSpec,
    phi_gen: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    phi_gen_wall: Option<f64>,
    seed: u64,
    check_interval_steps: u64,
    damping: f64,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    damping_in_flight_off: bool,
    min_time_s: f64,
    ke_ratio: f64,
    unbalanced: f64,
    ke_ratio_unbalanced: f64,
    max_time_s: f64,
    #[serde(skip_serializing_if = "StabilityChecks::is_default")]
    stability: &'a StabilityChecks,
    /// A potential-particle sample's solver, named even at its default: samples of the
    /// interior-point solver, the default before, are not read for the Newton solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    potential_solver: Option<PotentialSolver>,
}

/// The cache key of a filled job's sample, as canonical JSON.
pub fn generation_key(job: &Job, dt: f64) -> String {
    let s = &job.stop;
    let key = GenerationKey {
        format: cache::FORMAT_VERSION,
        device: job.device,
        model: job.model,
        grain: job.grain.as_ref(),
        sizes: job.sizes.as_ref(),
        geometry: &job.device_geometry(),
        n_part: job.n_part(),
        rho: job.rho,
        dt,
        contact: &job.contact,
        phi_gen: job.phi_gen.expect("filled job"),
        phi_gen_wall: job.phi_gen_wall,
        seed: job.seed,
        check_interval_steps: s.check_interval_steps,
        damping: s.generation_damping,
        damping_in_flight_off: !s.generation_damping_in_flight,
        min_time_s: s.generation_min_time_s,
        ke_ratio: s.generation_ke_ratio,
        unbalanced: s.generation_unbalanced,
        ke_ratio_unbalanced: s.generation_ke_ratio_unbalanced,
        max_time_s: s.generation_max_time_s,
        stability: &job.stability,
        potential_solver: (job.model == Model::Potential).then_some(job.potential_solver),
    };
    serde_json::to_string(&key).expect("plain data")
}

/// What a job's generation is made of.
pub fn generation_spec(job: &Job) -> GenerationSpec {
    let (dt, _) = job.time_step();
    GenerationSpec {
        geometry: job.device_geometry(),
        n_part: job.n_part(),
        rho: job.rho,
        dt,
        contact: job.contact.model(),
        phi_gen: job.phi_gen.expect("filled"),
        phi_gen_wall: job.phi_gen_wall,
        seed: job.seed,
        stop: job.stop.clone(),
        stability: job.stability.clone(),
        mix: job.mix(),
        potential_solver: job.potential_solver,
    }
}

/// What the generation phase produced.
pub(super) struct GenerationReport {
    /// The settled sample, or why there is none: `NotSettled` or `Unstable`.
    pub sample: Result<Sample, GenerationError>,
    pub from_cache: bool,
    /// The sample's cache file (with a cache).
    pub sample_file: Option<String>,
    /// Wall seconds, earlier attempts included (on a cache hit: the read).
    pub wall_s: f64,
}

/// The sample from the cache, or generated from `start` (and then cached). `r`: the result
/// so far, as the observer keeps it in checkpoints.
pub(super) fn generation_phase(
    job: &Job,
    opts: &RunOptions,
    r: &RunResult,
    start: GenerationStart,
    observer: &mut RunObserver,
) -> Result<GenerationReport, RunError> {
    let clock = Instant::now();
    let prior = r.wall_s_generation;
    let key = generation_key(job, r.dt);
    let cached = match start {
        GenerationStart::Resumed { .. } => None,
        _ => opts.cache_dir.as_ref().and_then(|d| cache::load(d, &key)),
    };
    let from_cache = cached.is_some();
    let sample = match cached {
        Some(s) => Ok(s),
        None => generated(job, opts, r, start, observer, (prior, clock))?,
    };
    let sample_file = match (&opts.cache_dir, &sample) {
        (Some(dir), Ok(s)) => Some(kept_in_cache(dir, &key, s, from_cache)?),
        _ => None,
    };
    Ok(GenerationReport {
        sample,
        from_cache,
        sample_file,
        wall_s: prior + clock.elapsed().as_secs_f64(),
    })
}

/// A generated sample, or the generation's end without one (not settled, unstable); an
/// interruption or another failure is the run's error.
fn generated(
    job: &Job,
    opts: &RunOptions,
    r: &RunResult,
    start: GenerationStart,
    observer: &mut RunObserver,
    (prior_s, clock): (f64, Instant),
) -> Result<Result<Sample, GenerationError>, RunError> {
    observer.context = Some(RunContext {
        result: r.clone(),
        prior_s,
        clock,
        initial: None,
        stage_s: Vec::new(),
    });
    let outcome = generate(&generation_spec(job), start, observer);
    observer.context = None;
    match outcome {
        Ok(s) => Ok(Ok(s)),
        Err(e @ (GenerationError::NotSettled { .. } | GenerationError::Unstable(_))) => Ok(Err(e)),
        Err(GenerationError::Interrupted { step }) => Err(interrupted(opts, step)),
        Err(e) => Err(RunError::Generation(e)),
    }
}

/// Writes a generated sample to the cache (a cached one is there already); its file.
fn kept_in_cache(
    dir: &std::path::Path,
    key: &str,
    sample: &Sample,
    from_cache: bool,
) -> Result<String, RunError> {
    let path = cache::path_for(dir, key);
    if !from_cache {
        cache::store(dir, key, sample).map_err(|source| RunError::Io {
            what: format!("writing the sample cache file {}", path.display()),
            source,
        })?;
    }
    Ok(path.display().to_string())
}

impl GenerationReport {
    /// Records the phase in `r`; the sample, or `None` when the run ended in the
    /// generation (`r` says why).
    pub fn record(self, r: &mut RunResult) -> Option<Sample> {
        r.sample_from_cache = self.from_cache;
        r.wall_s_generation = self.wall_s;
        let d = &mut r.diagnostics;
        match self.sample {
            Ok(sample) => {
                let s = &sample.settle;
                r.sample_file = self.sample_file;
                r.steps_generation = s.steps;
                r.sim_time_generation_s = s.sim_time_s;
                d.generation_ke_ratio = Some(s.ke_ratio);
                d.generation_unbalanced = Some(s.unbalanced);
                d.peak_overlap_generation = Some(s.peak_overlap);
                d.energy_error_generation = Some(s.energy_error);
                d.phase = "collapse".into();
                r.initial_particles = sample.bodies.len();
                if let Some(sizes) = &mut r.sizes {
                    sizes.count_sample(sample.bodies.iter().map(|b| b.template));
                }
                Some(sample)
            }
            Err(GenerationError::NotSettled {
                ke_ratio,
                unbalanced,
                steps,
                peak_overlap,
                energy_error,
                ..
            }) => {
                d.generation_ke_ratio = Some(ke_ratio);
                d.generation_unbalanced = Some(unbalanced);
                d.peak_overlap_generation = Some(peak_overlap);
                d.energy_error_generation = Some(energy_error);
                r.status = RunStatus::NotSettled;
                r.steps_generation = steps;
                r.notes
                    .push("the sample did not settle: no collapse was run".into());
                None
            }
            Err(GenerationError::Unstable(u)) => {
                d.unstable_step = Some(u.step);
                d.peak_overlap_generation = Some(u.peak_overlap);
                d.energy_error_generation = Some(u.energy_error);
                d.unstable_reason = Some(u.reason);
                r.status = RunStatus::Unstable;
                None
            }
            Err(e) => unreachable!("the phase returns its other ends as errors: {e}"),
        }
    }
}
