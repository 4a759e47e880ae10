//! What one step of one grain costs on this machine, per phase: measured by a short
//! calibration run (cached per machine and program version), or taken from a campaign's
//! own stored runs.

use crate::campaign::run_one::{JobOutcome, run_one, single_thread_pool};
use crate::dem::potential::Solver;
use crate::run::{Job, Model, RunOptions, RunResult};
use crate::scene::DeviceKind;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where a rate comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RateSource {
    /// The built-in calibration run on this machine.
    Calibration,
    /// The campaign's own stored runs.
    CampaignRuns,
}

/// Wall seconds per grain-step of each phase, on one core, and per grain of the
/// measurements.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rates {
    pub generation_s_per_grain_step: f64,
    pub collapse_s_per_grain_step: f64,
    pub measure_s_per_grain: f64,
    pub source: RateSource,
    /// Runs the rates were taken from.
    pub runs: usize,
}

/// What sets a grain-step's cost: the device, the shape model and, for potential particles,
/// their contact solver (the interior-point one costs several times Newton's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CostKind {
    pub device: DeviceKind,
    pub model: Model,
    /// The default for clumps, which have no such solver.
    pub solver: Solver,
}

impl CostKind {
    pub fn of(job: &Job) -> Self {
        Self {
            device: job.device,
            model: job.model,
            solver: match job.model {
                Model::Potential => job.potential_solver,
                Model::Clump => Solver::default(),
            },
        }
    }

    /// `PlaneStrain Potential`, with a solver other than the default named.
    pub fn label(&self) -> String {
        let base = format!("{:?} {:?}", self.device, self.model);
        if self.solver.is_default() {
            base
        } else {
            let name = serde_json::to_value(self.solver).expect("plain data");
            format!("{base} ({})", name.as_str().unwrap_or_default())
        }
    }
}

/// The calibration job of a device and shape model (and solver): a small heap that goes through every
/// phase in seconds (300 clumps or 40 potential particles; plane strain at V/V_ref 10^4,
/// where the collapse is a flow; the axisymmetric device at 10, a slow slide as in its
/// series, stopped after 1 cm).
pub fn calibration_job(kind: CostKind) -> Job {
    let CostKind {
        device,
        model,
        solver,
    } = kind;
    let mut job = serde_json::json!({
        "device": device,
        "model": model,
        "n_part": 300,
        "rho": 10000,
        "wall_speed_factor": 10000,
        "seed": 1,
    });
    if device == DeviceKind::Axisymmetric {
        job["wall_speed_factor"] = 10.into();
        job["geometry"] = serde_json::json!({"wall_travel": 0.01});
    }
    if model == Model::Potential {
        job["n_part"] = 40.into();
        job["contact"] = serde_json::json!({"damping": "ratio"});
        job["potential_solver"] = serde_json::to_value(solver).expect("plain data");
    }
    Job::from_json(&job.to_string()).expect("a valid calibration job")
}

impl Rates {
    /// The pooled rates of stored runs (total time over total grain-steps, phase by phase):
    /// `None` without a run that generated its own sample.
    pub fn from_runs(runs: &[StoredCost]) -> Option<Self> {
        let own: Vec<&StoredCost> = runs.iter().filter(|r| !r.sample_from_cache).collect();
        let gen_steps: f64 = own.iter().map(|r| r.generation_grain_steps).sum();
        let col_steps: f64 = runs.iter().map(|r| r.collapse_grain_steps).sum();
        let grains: f64 = runs.iter().map(|r| r.grains).sum();
        (gen_steps > 0.0 && col_steps > 0.0 && grains > 0.0).then(|| Self {
            generation_s_per_grain_step: own.iter().map(|r| r.wall_s_generation).sum::<f64>()
                / gen_steps,
            collapse_s_per_grain_step: runs.iter().map(|r| r.wall_s_collapse).sum::<f64>()
                / col_steps,
            measure_s_per_grain: runs.iter().map(|r| r.wall_s_measure).sum::<f64>() / grains,
            source: RateSource::CampaignRuns,
            runs: runs.len(),
        })
    }
}

/// The cost figures of one stored run.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredCost {
    pub sample_from_cache: bool,
    pub generation_grain_steps: f64,
    pub collapse_grain_steps: f64,
    pub grains: f64,
    pub wall_s_generation: f64,
    pub wall_s_collapse: f64,
    pub wall_s_measure: f64,
    pub sim_time_generation_s: f64,
    pub sim_time_collapse_s: f64,
}

impl StoredCost {
    /// From a run's result, as the store would hold it.
    pub fn from_result(r: &RunResult) -> Self {
        let grains = r.initial_particles as f64;
        Self {
            sample_from_cache: r.sample_from_cache,
            generation_grain_steps: r.steps_generation as f64 * r.job.n_part() as f64,
            collapse_grain_steps: r.steps_collapse as f64 * grains,
            grains,
            wall_s_generation: r.wall_s_generation,
            wall_s_collapse: r.wall_s_collapse,
            wall_s_measure: r.wall_s_measure,
            sim_time_generation_s: r.sim_time_generation_s,
            sim_time_collapse_s: r.sim_time_s,
        }
    }

    /// From a stored result's columns (the store's `results` row, as `job_rows` gives it).
    pub fn from_columns(
        n_part: usize,
        c: &serde_json::Map<String, serde_json::Value>,
    ) -> Option<Self> {
        let f = |k: &str| c.get(k).and_then(|v| v.as_f64());
        let grains = f("initial_particles")?;
        Some(Self {
            sample_from_cache: c
                .get("sample_from_cache")
                .and_then(|v| v.as_bool().or_else(|| v.as_i64().map(|i| i != 0)))
                .unwrap_or(false),
            generation_grain_steps: f("steps_generation")? * n_part as f64,
            collapse_grain_steps: f("steps_collapse")? * grains,
            grains,
            wall_s_generation: f("wall_s_generation")?,
            wall_s_collapse: f("wall_s_collapse")?,
            wall_s_measure: f("wall_s_measure").unwrap_or(0.0),
            sim_time_generation_s: f("sim_time_generation_s")?,
            sim_time_collapse_s: f("sim_time_s")?,
        })
    }
}

/// Identifies this machine and program for the calibration cache: a figure measured
/// elsewhere, or by another version, is not reused.
fn machine_tag() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let host = std::fs::read_to_string("/etc/hostname").unwrap_or_default();
    format!(
        "{} | {} | {} | {}",
        env!("CARGO_PKG_VERSION"),
        host.trim(),
        cpu,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    )
}

/// Raised whenever the kernel's cost per grain-step changes on purpose (a new default
/// solver), so that a calibration of the earlier kernel is measured again, not reused.
const KERNEL_REVISION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct CachedRates {
    machine: String,
    /// [`KERNEL_REVISION`] when measured (0: before it was recorded).
    #[serde(default)]
    kernel: u32,
    job: Job,
    rates: Rates,
}

fn cache_file(dir: &Path, kind: CostKind) -> PathBuf {
    let model = match (kind.model, kind.solver) {
        (Model::Clump, _) => "clump",
        (Model::Potential, Solver::Newton) => "potential",
        (Model::Potential, Solver::InteriorPoint) => "potential-interior-point",
    };
    dir.join(format!("plan-rates-{}-{model}.json", kind.device.name()))
}

/// The calibrated rates in `cache_dir`, if this machine and version measured them with the
/// current calibration job.
pub fn cached(kind: CostKind, cache_dir: &Path) -> Option<Rates> {
    let machine = machine_tag();
    let job = calibration_job(kind);
    std::fs::read_to_string(cache_file(cache_dir, kind))
        .ok()
        .and_then(|t| serde_json::from_str::<CachedRates>(&t).ok())
        .filter(|c| c.machine == machine && c.kernel == KERNEL_REVISION && c.job == job)
        .map(|c| c.rates)
}

/// The calibrated rates of a device and model: read from `cache_dir` when this machine and
/// version measured them, else measured now (seconds) and stored there.
pub fn calibrated(kind: CostKind, cache_dir: &Path) -> Result<Rates, String> {
    if let Some(rates) = cached(kind, cache_dir) {
        return Ok(rates);
    }
    let job = calibration_job(kind);
    let rates = calibrate(&job)?;
    let record = CachedRates {
        machine: machine_tag(),
        kernel: KERNEL_REVISION,
        job,
        rates,
    };
    // A cache that cannot be written only costs the next plan a few seconds.
    let _ = std::fs::create_dir_all(cache_dir).and_then(|()| {
        std::fs::write(
            cache_file(cache_dir, kind),
            serde_json::to_string_pretty(&record).expect("plain data"),
        )
    });
    Ok(rates)
}

/// Runs a calibration job on one thread, as a campaign's worker would.
pub fn calibrate(job: &Job) -> Result<Rates, String> {
    let pool = single_thread_pool()?;
    let json = serde_json::to_string(job).expect("plain data");
    let result = match run_one(&pool, &json, &RunOptions::default()) {
        JobOutcome::Done(r) => r,
        JobOutcome::Failed(e) | JobOutcome::Interrupted(e) => return Err(e),
    };
    Rates::from_runs(&[StoredCost::from_result(&result)])
        .map(|r| Rates {
            source: RateSource::Calibration,
            ..r
        })
        .ok_or_else(|| {
            "the calibration run did not go through both phases: its rates are undefined".into()
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cost(cached: bool, generation: f64, col: f64) -> StoredCost {
        StoredCost {
            sample_from_cache: cached,
            generation_grain_steps: generation,
            collapse_grain_steps: col,
            grains: 100.0,
            wall_s_generation: generation * 1e-6,
            wall_s_collapse: col * 2e-6,
            wall_s_measure: 1.0,
            sim_time_generation_s: 0.7,
            sim_time_collapse_s: 2.0,
        }
    }

    #[test]
    fn stored_runs_pool_their_times_and_skip_cached_generations() {
        // A run that read its sample from the cache spent no generation time: it must not
        // make generation look free.
        let mut cached = cost(true, 1e6, 1e6);
        cached.wall_s_generation = 0.0;
        let r = Rates::from_runs(&[cost(false, 1e6, 1e6), cached]).unwrap();
        assert!((r.generation_s_per_grain_step - 1e-6).abs() < 1e-15);
        assert!((r.collapse_s_per_grain_step - 2e-6).abs() < 1e-15);
        assert!((r.measure_s_per_grain - 0.01).abs() < 1e-15);
        assert_eq!((r.source, r.runs), (RateSource::CampaignRuns, 2));
        assert!(Rates::from_runs(&[cost(true, 1e6, 1e6)]).is_none());
        assert!(Rates::from_runs(&[]).is_none());
    }
}
