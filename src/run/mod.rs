//! One job end to end: the sample from the cache or a fresh generation, the collapse and
//! repose, the measurements of the initial sample and of the heap, each phase timed.

pub mod job;
pub mod progress;
pub mod result;
pub mod snapshot;
pub mod vtk;

pub use job::{ContactSpec, Job, Model, WallSpeedFactor};
pub use result::{Diagnostics, RunResult, SleepReport};
pub use snapshot::snapshot_of;

use crate::dem::Params;
use crate::measure::{Measurements, StateKind, measure_heap};
use crate::scene::generation::GenerationError;
use crate::scene::walls::Release;
use crate::scene::{
    DeviceGeometry, DeviceKind, GenerationSpec, RunStatus, Sample, StabilityChecks, cache,
    collapse, generate, generation_height, run_world,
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
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    InvalidJob(String),
    #[error("sample generation: {0}")]
    Generation(GenerationError),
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

/// Runs one job.
pub fn run_job(job: &Job, opts: &RunOptions) -> Result<RunResult, RunError> {
    let (job, warnings) = job.filled().map_err(RunError::InvalidJob)?;
    for w in &warnings {
        tracing::warn!("{w}");
    }
    let geom = job.device_geometry();
    let model = job.model.grain_model();
    let template = model.template();
    let r_clump = crate::scene::circumscribed_radius(&template);
    let (dt, t_ref) = job.time_step();
    let n_part = job.n_part();
    let mut r = RunResult {
        status: RunStatus::Unstable,
        device: job.device,
        n_part,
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
        sample_from_cache: false,
        sample_file: None,
        diagnostics: Diagnostics {
            phase: "generation".into(),
            ..Diagnostics::default()
        },
        stage_s_collapse: Default::default(),
        rebuilds_collapse: 0,
        sleep: None,
        notes: Vec::new(),
        warnings,
        measurements: Measurements::default(),
        job: job.clone(),
    };
    let mut observer = RunObserver::new(opts.progress, opts.vtk.clone());

    // Generation, or the cache.
    let started = Instant::now();
    let key = generation_key(&job, dt);
    let cached = opts.cache_dir.as_ref().and_then(|d| cache::load(d, &key));
    r.sample_from_cache = cached.is_some();
    let sample: Sample = match cached {
        Some(s) => s,
        None => {
            let spec = GenerationSpec {
                geometry: geom.clone(),
                n_part,
                rho: job.rho,
                dt,
                contact: job.contact.model(),
                phi_gen: job.phi_gen.expect("filled"),
                phi_gen_wall: job.phi_gen_wall,
                seed: job.seed,
                stop: job.stop.clone(),
                stability: job.stability.clone(),
                model,
            };
            match generate(&spec, &mut observer) {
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
                    r.wall_s_generation = started.elapsed().as_secs_f64();
                    return Ok(r);
                }
                Err(GenerationError::Unstable(u)) => {
                    r.status = RunStatus::Unstable;
                    r.diagnostics.unstable_step = Some(u.step);
                    r.diagnostics.peak_overlap_generation = Some(u.peak_overlap);
                    r.diagnostics.energy_error_generation = Some(u.energy_error);
                    r.diagnostics.unstable_reason = Some(u.reason);
                    r.wall_s_generation = started.elapsed().as_secs_f64();
                    return Ok(r);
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
    r.wall_s_generation = started.elapsed().as_secs_f64();
    r.steps_generation = sample.settle.steps;
    r.sim_time_generation_s = sample.settle.sim_time_s;
    r.diagnostics.generation_ke_ratio = Some(sample.settle.ke_ratio);
    r.diagnostics.generation_unbalanced = Some(sample.settle.unbalanced);
    r.diagnostics.peak_overlap_generation = Some(sample.settle.peak_overlap);
    r.diagnostics.energy_error_generation = Some(sample.settle.energy_error);
    r.initial_particles = sample.bodies.len();

    // Collapse and repose.
    let started = Instant::now();
    r.diagnostics.phase = "collapse".into();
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
    let height = generation_height(&geom, n_part, r_clump);
    let mut world = run_world(&sample, job.rho, params, &geom, height, model);
    // One step with the walls at rest: the sample's contacts exist for the initial measurement.
    if let Err(u) = world.step() {
        r.diagnostics.unstable_step = Some(u.step);
        r.diagnostics.unstable_reason = Some(u.reason);
        return Ok(r);
    }
    let initial = snapshot_of(&mut world, geom.measure_device());
    if let Some(path) = &opts.save_sample {
        write_snapshot(path, &initial, "the settled sample")?;
    }
    let outcome = collapse(&mut world, &geom, job.release(), &job.stop, &mut observer);
    if let Some(e) = observer.finish(&mut world) {
        r.warnings.push(format!("VTK output: {e}"));
    }
    r.wall_s_collapse = started.elapsed().as_secs_f64();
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
    r.stage_s_collapse = world
        .stage_times()
        .seconds()
        .iter()
        .map(|(n, s)| (n.to_string(), *s))
        .collect();
    r.rebuilds_collapse = world.rebuild_count();
    r.diagnostics.peak_overlap_collapse = Some(world.peak_overlap_fraction());
    r.diagnostics.energy_error_end = Some(world.energy_error_fraction());
    if let Some(rule) = world.params.sleep {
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

    // Measurements: the initial sample always; the heap only at rest.
    let started = Instant::now();
    let initial_m = measure_heap(&initial, &job.measure, StateKind::Initial);
    let end = snapshot_of(&mut world, geom.measure_device());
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
    r.wall_s_measure = started.elapsed().as_secs_f64();
    if let Some(path) = &opts.save_state {
        write_snapshot(path, &end, "the end state")?;
    }
    Ok(r)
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
    m.aor_jgs_deg = None;
    m.void_ratio_final = None;
    for key in ["final.aor", "final.void_ratio_subvolume"] {
        m.errors.insert(key.into(), why.into());
    }
}
