//! One job end to end as phases, each returning its typed report that the run records in
//! its result: the sample from the cache or a fresh generation (`generation`), the
//! collapse's start with the initial measurements and the collapse and repose
//! (`collapse`), the heap's measurements (`measurement`), each timed.

pub mod checkpoint;
mod collapse;
mod generation;
pub mod job;
mod measurement;
pub mod progress;
pub mod record;
pub mod result;
pub mod snapshot;
pub mod vtk;

pub use job::{ContactSpec, Job, Model, WallSpeedFactor};
pub use result::{Diagnostics, RunResult, SleepReport};
pub use snapshot::snapshot_of;

pub(crate) use collapse::add_stage_times;
pub use generation::{generation_key, generation_spec};

use crate::measure::Measurements;
use crate::scene::generation::GenerationError;
use crate::scene::walls::Release;
use crate::scene::{GenerationStart, Phase, RunStatus, empty_run_world, generation_world};
use collapse::{CollapseReport, CollapseStart, collapse_context, collapse_phase, start_collapse};
use generation::generation_phase;
use measurement::measurement_phase;
use progress::RunObserver;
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
    from_generation(&job, opts, r, GenerationStart::Fresh, &mut observer)
}

/// The run from its generation phase on: the sample, the collapse's start, the collapse.
fn from_generation(
    job: &Job,
    opts: &RunOptions,
    mut r: RunResult,
    start: GenerationStart,
    observer: &mut RunObserver,
) -> Result<RunResult, RunError> {
    let generated = generation_phase(job, opts, &r, start, observer)?;
    let Some(sample) = generated.record(&mut r) else {
        return Ok(r);
    };
    let clock = Instant::now();
    let Some(start) = start_collapse(job, opts, &mut r, &sample)? else {
        return Ok(r);
    };
    drop(sample);
    let prior = (clock.elapsed().as_secs_f64(), Vec::new());
    from_collapse(job, opts, r, start, prior, observer)
}

/// The run from its collapse phase on: the collapse and repose, then the measurements.
/// `prior`: the collapse's wall time and kernel stage times of earlier attempts.
fn from_collapse(
    job: &Job,
    opts: &RunOptions,
    mut r: RunResult,
    start: CollapseStart,
    prior: (f64, Vec<(String, f64)>),
    observer: &mut RunObserver,
) -> Result<RunResult, RunError> {
    let collapsed = collapse_phase(job, opts, &r, start, prior, observer)?;
    collapsed.record(&mut r);
    let CollapseReport {
        mut world,
        outcome,
        initial,
        ..
    } = collapsed;
    let measured = measurement_phase(job, opts, r.status, &mut world, initial, &outcome)?;
    measured.record(job, &mut r);
    Ok(r)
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
            let mut world = generation_world(&generation_spec(job));
            world
                .restore_state(&saved.world)
                .map_err(Resume::Unusable)?;
            observer.resume_vtk(vtk, Phase::Generation);
            let start = GenerationStart::Resumed {
                world: Box::new(world),
                peak,
            };
            from_generation(job, opts, result, start, observer).map_err(Resume::Failed)
        }
        checkpoint::Stage::Collapse {
            state,
            initial,
            stage_s,
        } => {
            let ctx = collapse_context(job);
            let mut world = empty_run_world(ctx.params.clone(), &ctx.geom, ctx.height, &ctx.mix);
            world
                .restore_state(&saved.world)
                .map_err(Resume::Unusable)?;
            observer.resume_vtk(vtk, Phase::Collapse);
            let start = CollapseStart {
                world,
                state: *state,
                initial: *initial,
            };
            let prior = (result.wall_s_collapse, stage_s);
            from_collapse(job, opts, result, start, prior, observer).map_err(Resume::Failed)
        }
    }
}

/// The result before the run: the job's figures, every count zero.
pub(crate) fn fresh_result(job: &Job, warnings: Vec<String>) -> RunResult {
    let (dt, t_ref) = job.time_step();
    let grain = job.grain();
    let indices = grain.indices();
    let index = |f: fn(&crate::scene::grain::GrainIndices) -> f64| indices.as_ref().ok().map(f);
    RunResult {
        status: RunStatus::Unstable,
        device: job.device,
        n_part: job.n_part(),
        seed: job.seed,
        dt,
        dt_fraction: dt / t_ref,
        t_ref_s: t_ref,
        t_rayleigh_s: (job.contact).rayleigh_time(job.smallest_contact_radius(), job.rho),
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
        grain_name: Some(grain.name().to_string()),
        grain_hash: Some(grain.hash().to_string()),
        grain_members: Some(grain.template().members.len()),
        grain_volume: Some(grain.volume()),
        grain_convexity: index(|i| i.convexity),
        grain_sphericity: index(|i| i.sphericity),
        grain_elongation: index(|i| i.elongation),
        grain_flatness: index(|i| i.flatness),
        grain_aspect_ratio: index(|i| i.aspect_ratio),
        size_ratio: job.sizes.as_ref().map(|_| job.mix().size_ratio()),
        sizes: result::SizesReport::of(job),
        sample_from_cache: false,
        sample_file: None,
        diagnostics: Diagnostics {
            phase: "generation".into(),
            overlap_limit: Some(job.overlap_limit()),
            ..Diagnostics::default()
        },
        stage_s_collapse: Default::default(),
        rebuilds_collapse: 0,
        sleep: None,
        resumed_from_steps: Vec::new(),
        checkpoints_set_aside: Vec::new(),
        notes: indices
            .err()
            .map(|e| format!("the grain's shape indices are missing: {e}"))
            .into_iter()
            .chain(job.mix().notes().iter().cloned())
            .collect(),
        warnings,
        measurements: Measurements::default(),
        job: job.clone(),
    }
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
