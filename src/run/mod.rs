//! One job end to end: the sample from the cache or a fresh generation, the collapse and
//! repose, the measurements of the initial sample and of the heap, each phase timed.

pub mod checkpoint;
pub mod job;
pub mod progress;
pub mod record;
pub mod result;
pub mod snapshot;
pub mod vtk;

pub use job::{ContactSpec, Job, Model, WallSpeedFactor};
pub use result::{Diagnostics, RunResult, SleepReport};
pub use snapshot::snapshot_of;

use crate::dem::{Params, World};
use crate::measure::{Measurements, StateKind, measure_heap};
use crate::scene::generation::GenerationError;
use crate::scene::walls::Release;
use crate::scene::{
    CollapseState, DeviceGeometry, DeviceKind, GenerationSpec, GenerationStart, Phase, RunStatus,
    Sample, StabilityChecks, cache, collapse, empty_run_world, generate, generation_height,
    generation_world, run_world,
};
use progress::RunObserver;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// How a run is carried out; none of it changes the result.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Directory of the sample cache; `None` generates every time and stores nothing.
    pub cache_dir: Option<PathBuf>,
    /// Progress bars on stderr (they hide themselves when stderr is not a terminal).
    pub progress: bool,
    /// Directory for VTK frames, and the simulated time between two frames, s.
    pub vtk: Option<(PathBuf, f64)>,
    /// Where to write the end state as a JSON snapshot (`aor-campaign measure` reads it).
    pub save_state: Option<PathBuf>,
    /// Where to write the settled sample, as the initial measurements see it, in the same
    /// format (`aor-campaign measure --kind initial`).
    pub save_sample: Option<PathBuf>,
    /// Checkpoints: where, how often, and the flag that stops the run at its next check.
    pub checkpoint: Option<checkpoint::Checkpointing>,
    /// Where the run leaves its progress record.
    pub record: Option<record::ProgressSink>,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    InvalidJob(String),
    #[error("sample generation: {0}")]
    Generation(GenerationError),
    /// Stopped on purpose (a signal) after writing its checkpoint.
    #[error("interrupted at step {world_step} of its phase; checkpoint {}", checkpoint.display())]
    Interrupted {
        world_step: u64,
        checkpoint: PathBuf,
    },
    #[error("{what}: {source}")]
    Io {
        what: String,
        source: std::io::Error,
    },
}

/// Everything that determines a generated sample: the sample cache's key.
#[derive(Serialize)]
struct GenerationKey<'a> {
    format: u32,
    device: DeviceKind,
    model: Model,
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
}

/// The cache key of a filled job's sample, as canonical JSON.
pub fn generation_key(job: &Job, dt: f64) -> String {
    let s = &job.stop;
    let key = GenerationKey {
        format: cache::FORMAT_VERSION,
        device: job.device,
        model: job.model,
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
    };
    serde_json::to_string(&key).expect("plain data")
}

/// Runs one job: from its checkpoint when one is there and sound, else from the start.
pub fn run_job(job: &Job, opts: &RunOptions) -> Result<RunResult, RunError> {
    let (job, warnings) = job.filled().map_err(RunError::InvalidJob)?;
    for w in &warnings {
        tracing::warn!("{w}");
    }
    let keeper = opts.checkpoint.clone().map(checkpoint::Keeper::new);
    let recorder = opts.record.clone().map(record::Recorder::new);
    let mut observer = RunObserver::new(opts.progress, opts.vtk.clone(), keeper, recorder);
    let (saved, set_aside) = match &opts.checkpoint {
        Some(c) => checkpoint::load(c),
        None => (None, None),
    };
    let mut set_aside: Vec<String> = set_aside.into_iter().collect();
    if let Some(saved) = saved {
        let c = opts.checkpoint.as_ref().expect("a checkpoint was loaded");
        match resume(&job, opts, saved, &mut observer) {
            Ok(mut r) => {
                r.checkpoints_set_aside.splice(0..0, set_aside);
                return Ok(r);
            }
            Err(Resume::Failed(e)) => return Err(e),
            Err(Resume::Unusable(why)) => set_aside.push(checkpoint::set_aside(c, &why)),
        }
    }
    let mut r = fresh_result(&job, warnings);
    r.checkpoints_set_aside = set_aside;
    let Some(sample) = generation_phase(&job, opts, &mut r, GenerationStart::Fresh, &mut observer)?
    else {
        return Ok(r);
    };
    let start = Instant::now();
    let Some((world, state, initial)) = start_collapse(&job, opts, &mut r, &sample)? else {
        return Ok(r);
    };
    drop(sample);
    let prior = start.elapsed().as_secs_f64();
    collapse_phase(
        &job,
        opts,
        r,
        world,
        state,
        initial,
        (prior, Vec::new()),
        &mut observer,
    )
}

/// The collapse's world from the settled sample, its one step with the walls at rest (the
/// sample's contacts exist for the initial measurement), the initial measurements and the
/// collapse's starting state; `None` when that step already failed (`r` says why).
fn start_collapse(
    job: &Job,
    opts: &RunOptions,
    r: &mut RunResult,
    sample: &Sample,
) -> Result<Option<(World, CollapseState, Measurements)>, RunError> {
    let ctx = collapse_context(job);
    let mut world = run_world(
        sample, job.rho, ctx.params, &ctx.geom, ctx.height, ctx.model,
    );
    if let Err(u) = world.step() {
        r.diagnostics.unstable_step = Some(u.step);
        r.diagnostics.unstable_reason = Some(u.reason);
        return Ok(None);
    }
    let initial = snapshot_of(&mut world, ctx.geom.measure_device());
    if let Some(path) = &opts.save_sample {
        write_snapshot(path, &initial, "the settled sample")?;
    }
    let started = Instant::now();
    let measured = measure_heap(&initial, &job.measure, StateKind::Initial);
    r.wall_s_measure = started.elapsed().as_secs_f64();
    let state = CollapseState::start(&world, &ctx.geom, job.release());
    Ok(Some((world, state, measured)))
}

/// Why a checkpoint did not give a result.
enum Resume {
    /// The run failed after the resume as it would have without it.
    Failed(RunError),
    /// The checkpoint cannot be used (its world does not restore): set it aside.
    Unusable(String),
}

/// Goes on from a checkpoint.
fn resume(
    job: &Job,
    opts: &RunOptions,
    saved: checkpoint::Saved,
    observer: &mut RunObserver,
) -> Result<RunResult, Resume> {
    let checkpoint::RunState {
        mut result,
        stage,
        vtk,
    } = saved.state;
    result.resumed_from_steps.push(saved.run_steps);
    tracing::info!(
        "job resumed from its checkpoint at run step {} ({} resume(s) so far)",
        saved.run_steps,
        result.resumed_from_steps.len()
    );
    match stage {
        checkpoint::Stage::Generation { peak } => {
            let spec = generation_spec(job);
            let mut world = generation_world(&spec);
            world
                .restore_state(&saved.world)
                .map_err(Resume::Unusable)?;
            observer.resume_vtk(vtk, Phase::Generation);
            let start = GenerationStart::Resumed {
                world: Box::new(world),
                peak,
            };
            let sample = generation_phase(job, opts, &mut result, start, observer)
                .map_err(Resume::Failed)?;
            let Some(sample) = sample else {
                return Ok(result);
            };
            let start = Instant::now();
            let started =
                start_collapse(job, opts, &mut result, &sample).map_err(Resume::Failed)?;
            let Some((world, state, initial)) = started else {
                return Ok(result);
            };
            let prior = start.elapsed().as_secs_f64();
            collapse_phase(
                job,
                opts,
                result,
                world,
                state,
                initial,
                (prior, Vec::new()),
                observer,
            )
            .map_err(Resume::Failed)
        }
        checkpoint::Stage::Collapse {
            state,
            initial,
            stage_s,
        } => {
            let ctx = collapse_context(job);
            let mut world = empty_run_world(ctx.params.clone(), &ctx.geom, ctx.height, ctx.model);
            world
                .restore_state(&saved.world)
                .map_err(Resume::Unusable)?;
            observer.resume_vtk(vtk, Phase::Collapse);
            let prior = (result.wall_s_collapse, stage_s);
            collapse_phase(job, opts, result, world, *state, *initial, prior, observer)
                .map_err(Resume::Failed)
        }
    }
}

/// The result before the run: the job's figures, every count zero.
pub(crate) fn fresh_result(job: &Job, warnings: Vec<String>) -> RunResult {
    let (dt, t_ref) = job.time_step();
    RunResult {
        status: RunStatus::Unstable,
        device: job.device,
        n_part: job.n_part(),
        seed: job.seed,
        dt,
        dt_fraction: dt / t_ref,
        t_ref_s: t_ref,
        rho: job.rho,
        wall_speed_m_s: match job.release() {
            Release::Speed(v) => Some(v),
            Release::Instant => None,
        },
        steps_generation: 0,
        steps_collapse: 0,
        sim_time_generation_s: 0.0,
        sim_time_s: 0.0,
        wall_s_generation: 0.0,
        wall_s_collapse: 0.0,
        wall_s_measure: 0.0,
        steps_per_s: 0.0,
        cundall_number: 0.0,
        initial_particles: 0,
        lost_particles: 0,
        remaining_particles: 0,
        heap_formed: false,
        n_side: None,
        sample_from_cache: false,
        sample_file: None,
        diagnostics: Diagnostics {
            phase: "generation".into(),
            ..Diagnostics::default()
        },
        stage_s_collapse: Default::default(),
        rebuilds_collapse: 0,
        sleep: None,
        resumed_from_steps: Vec::new(),
        checkpoints_set_aside: Vec::new(),
        notes: Vec::new(),
        warnings,
        measurements: Measurements::default(),
        job: job.clone(),
    }
}

fn generation_spec(job: &Job) -> GenerationSpec {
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
        model: job.model.grain_model(),
    }
}

/// The sample, from the cache or generated (and then cached); `None` when the run ended
/// in the generation (not settled, unstable), with `r` saying why.
fn generation_phase(
    job: &Job,
    opts: &RunOptions,
    r: &mut RunResult,
    start: GenerationStart,
    observer: &mut RunObserver,
) -> Result<Option<Sample>, RunError> {
    let clock = Instant::now();
    let prior = r.wall_s_generation;
    let elapsed = |clock: Instant| prior + clock.elapsed().as_secs_f64();
    let key = generation_key(job, r.dt);
    let resumed = matches!(start, GenerationStart::Resumed { .. });
    let cached = if resumed {
        None
    } else {
        opts.cache_dir.as_ref().and_then(|d| cache::load(d, &key))
    };
    r.sample_from_cache = cached.is_some();
    let sample: Sample = match cached {
        Some(s) => s,
        None => {
            observer.context = Some(progress::RunContext {
                result: r.clone(),
                prior_s: prior,
                clock,
                initial: None,
                stage_s: Vec::new(),
            });
            let outcome = generate(&generation_spec(job), start, observer);
            observer.context = None;
            match outcome {
                Ok(s) => s,
                Err(GenerationError::NotSettled {
                    ke_ratio,
                    unbalanced,
                    steps,
                    peak_overlap,
                    energy_error,
                    ..
                }) => {
                    r.status = RunStatus::NotSettled;
                    r.steps_generation = steps;
                    r.diagnostics.generation_ke_ratio = Some(ke_ratio);
                    r.diagnostics.generation_unbalanced = Some(unbalanced);
                    r.diagnostics.peak_overlap_generation = Some(peak_overlap);
                    r.diagnostics.energy_error_generation = Some(energy_error);
                    r.notes
                        .push("the sample did not settle: no collapse was run".into());
                    r.wall_s_generation = elapsed(clock);
                    return Ok(None);
                }
                Err(GenerationError::Unstable(u)) => {
                    r.status = RunStatus::Unstable;
                    r.diagnostics.unstable_step = Some(u.step);
                    r.diagnostics.peak_overlap_generation = Some(u.peak_overlap);
                    r.diagnostics.energy_error_generation = Some(u.energy_error);
                    r.diagnostics.unstable_reason = Some(u.reason);
                    r.wall_s_generation = elapsed(clock);
                    return Ok(None);
                }
                Err(GenerationError::Interrupted { step }) => {
                    return Err(interrupted(opts, step));
                }
                Err(e) => return Err(RunError::Generation(e)),
            }
        }
    };
    if let Some(dir) = &opts.cache_dir {
        let path = cache::path_for(dir, &key);
        if !r.sample_from_cache {
            cache::store(dir, &key, &sample).map_err(|source| RunError::Io {
                what: format!("writing the sample cache file {}", path.display()),
                source,
            })?;
        }
        r.sample_file = Some(path.display().to_string());
    }
    r.wall_s_generation = elapsed(clock);
    r.steps_generation = sample.settle.steps;
    r.sim_time_generation_s = sample.settle.sim_time_s;
    r.diagnostics.generation_ke_ratio = Some(sample.settle.ke_ratio);
    r.diagnostics.generation_unbalanced = Some(sample.settle.unbalanced);
    r.diagnostics.peak_overlap_generation = Some(sample.settle.peak_overlap);
    r.diagnostics.energy_error_generation = Some(sample.settle.energy_error);
    r.initial_particles = sample.bodies.len();
    r.diagnostics.phase = "collapse".into();
    Ok(Some(sample))
}

fn interrupted(opts: &RunOptions, step: u64) -> RunError {
    let c = opts
        .checkpoint
        .as_ref()
        .expect("only a checkpointing run stops");
    RunError::Interrupted {
        world_step: step,
        checkpoint: c.path(),
    }
}

/// What the collapse's world is built from.
struct CollapseContext {
    geom: DeviceGeometry,
    model: crate::scene::GrainModel,
    params: Params,
    height: f64,
}

fn collapse_context(job: &Job) -> CollapseContext {
    let geom = job.device_geometry();
    let model = job.model.grain_model();
    let r_clump = crate::scene::circumscribed_radius(&model.template());
    let (dt, _) = job.time_step();
    let mut params = Params {
        dt,
        seed: job.seed,
        contact: job.contact.model(),
        local_damping: 0.0,
        sleep: job
            .sleep
            .rule(r_clump, Params::default().gravity.norm(), dt),
        ..Params::default()
    };
    job.stability.apply(&mut params);
    let height = generation_height(&geom, job.n_part(), r_clump);
    CollapseContext {
        geom,
        model,
        params,
        height,
    }
}

/// Adds `world`'s kernel stage times to `into` (by stage name).
pub(crate) fn add_stage_times(into: &mut Vec<(String, f64)>, world: &World) {
    for (name, s) in world.stage_times().seconds() {
        match into.iter_mut().find(|(n, _)| n == name) {
            Some((_, t)) => *t += s,
            None => into.push((name.to_string(), s)),
        }
    }
}

/// The collapse and repose from `state`, then the measurements. `prior`: the collapse's
/// wall time and kernel stage times of earlier attempts.
#[allow(clippy::too_many_arguments)]
fn collapse_phase(
    job: &Job,
    opts: &RunOptions,
    mut r: RunResult,
    mut world: World,
    state: CollapseState,
    initial: Measurements,
    prior: (f64, Vec<(String, f64)>),
    observer: &mut RunObserver,
) -> Result<RunResult, RunError> {
    let clock = Instant::now();
    let geom = job.device_geometry();
    observer.context = Some(progress::RunContext {
        result: r.clone(),
        prior_s: prior.0,
        clock,
        initial: Some(initial),
        stage_s: prior.1,
    });
    let outcome = collapse(&mut world, &geom, state, &job.stop, observer);
    let ctx = observer.context.take().expect("set above");
    let initial = ctx.initial.expect("set above");
    let outcome = match outcome {
        Ok(o) => o,
        Err(i) => return Err(interrupted(opts, i.step)),
    };
    if let Some(e) = observer.finish(&mut world) {
        r.warnings.push(format!("VTK output: {e}"));
    }
    r.wall_s_collapse = ctx.prior_s + clock.elapsed().as_secs_f64();
    if let Some(s) = world.potential_stats() {
        // Never silent: every solve that missed its tolerance is in the result.
        r.notes.push(format!(
            "potential-particle contact detection in the collapse: {} solves, {} failed from their start and were retried cold, {} unresolved (the previous force held for that step)",
            s.detections, s.failures, s.unresolved
        ));
        if s.unresolved > 0 {
            r.warnings.push(format!(
                "{} potential-particle contact solves did not converge",
                s.unresolved
            ));
        }
    }
    r.status = outcome.status;
    let mut stage_s = ctx.stage_s;
    add_stage_times(&mut stage_s, &world);
    r.stage_s_collapse = stage_s.into_iter().collect();
    r.rebuilds_collapse = world.rebuild_count();
    r.diagnostics.peak_overlap_collapse = Some(world.peak_overlap_fraction());
    r.diagnostics.energy_error_end = Some(world.energy_error_fraction());
    if let Some(rule) = world.params().sleep {
        let s = world.sleep_stats();
        r.sleep = Some(SleepReport {
            asleep_fraction: s.asleep_fraction(),
            fell_asleep: s.fell_asleep,
            woken: s.woken,
            asleep_end: s.asleep_now,
            speed_m_s: rule.speed,
            calm_steps: rule.calm_steps,
        });
    }
    r.steps_collapse = world.step_count();
    r.sim_time_s = outcome.sim_time_s;
    r.steps_per_s = r.steps_collapse as f64 / r.wall_s_collapse.max(1e-9);
    r.cundall_number = r.initial_particles as f64 * r.steps_per_s;
    r.lost_particles = outcome.lost;
    r.remaining_particles = outcome.remaining;
    r.heap_formed = outcome.wall_opened && outcome.lost > 0;
    let d = &mut r.diagnostics;
    d.wall_finished_at_s = outcome.wall_finished_at_s;
    d.wall_travel_m = Some(outcome.wall_travel_m);
    d.wall_removed = outcome.wall_removed;
    d.kinetic_end_j = Some(outcome.kinetic_end);
    d.kinetic_peak_j = Some(outcome.kinetic_peak);
    d.ke_ratio = Some(outcome.ke_ratio);
    d.unbalanced = outcome.unbalanced.is_finite().then_some(outcome.unbalanced);
    if let Some(u) = &outcome.unstable {
        d.unstable_step = Some(u.step);
        d.unstable_reason = Some(u.reason.clone());
    }
    measurement_phase(job, opts, &mut r, &mut world, initial, &outcome)?;
    Ok(r)
}

/// The heap, at rest only, with the initial sample's measurements.
fn measurement_phase(
    job: &Job,
    opts: &RunOptions,
    r: &mut RunResult,
    world: &mut World,
    initial_m: Measurements,
    outcome: &crate::scene::CollapseOutcome,
) -> Result<(), RunError> {
    let started = Instant::now();
    let geom = job.device_geometry();
    let end = snapshot_of(world, geom.measure_device());
    r.measurements = if r.status == RunStatus::Settled {
        measure_heap(&end, &job.measure, StateKind::Final).merged(initial_m)
    } else {
        r.notes.push(format!(
            "the run ended {}: the heap was not measured",
            match r.status {
                RunStatus::NotSettled => "not settled",
                _ => "unstable",
            }
        ));
        initial_m
    };
    if !outcome.wall_opened {
        without_heap_quantities(&mut r.measurements);
        r.notes.push(
            "the moving wall never opened (geometry.wall_travel = 0): the sample stayed in its closed container and no heap formed, so no angle of repose (nor heap-shaped void ratio) was measured"
                .into(),
        );
    } else if outcome.lost == 0 {
        r.notes
            .push("no grain left the container: the heap may not have formed".into());
    }
    r.n_side = n_side(job, &r.measurements);
    r.wall_s_measure += started.elapsed().as_secs_f64();
    if let Some(path) = &opts.save_state {
        write_snapshot(path, &end, "the end state")?;
    }
    Ok(())
}

/// `N_side = L_eta / (v_grain (1 + e_0))^(1/3)` ([`RunResult::n_side`]).
fn n_side(job: &Job, m: &Measurements) -> Option<f64> {
    if job.model != Model::Clump {
        return None;
    }
    let l_eta = match job.device_geometry() {
        DeviceGeometry::PlaneStrain { l_par, .. } => l_par,
        DeviceGeometry::Axisymmetric { r_cyl, .. } => r_cyl,
    };
    let e0 = m.void_ratio_initial_reference.or(m.void_ratio_initial)?;
    let v = job.model.grain_model().template().volume;
    Some(l_eta / (v * (1.0 + e0)).cbrt())
}

fn write_snapshot(
    path: &std::path::Path,
    snapshot: &crate::measure::Snapshot,
    what: &str,
) -> Result<(), RunError> {
    let text = serde_json::to_string(snapshot).expect("plain data");
    std::fs::write(path, text).map_err(|source| RunError::Io {
        what: format!("writing {what} {}", path.display()),
        source,
    })
}

/// Clears what only a heap has (its slope, its heap-shaped sub-volume), saying why.
fn without_heap_quantities(m: &mut Measurements) {
    let why = "no heap: the moving wall never opened";
    m.aor_deg = None;
    m.aor_std_deg = None;
    m.aor_linear = None;
    m.aor_quad = None;
    m.aor_scan.clear();
    m.aor_profile.clear();
    m.aor_jgs_deg = None;
    m.void_ratio_final = None;
    for key in ["final.aor", "final.void_ratio_subvolume"] {
        m.errors.insert(key.into(), why.into());
    }
}
