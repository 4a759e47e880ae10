//! `aor-campaign simulate`: one complete run from flags or a job file.

use crate::campaign::canonical::job_key;
use crate::run::checkpoint::{self, Checkpointing, StopFlag};
use crate::run::{Job, RunError, RunOptions, RunResult, WallSpeedFactor, run_job};
use crate::scene::DeviceKind;
use anyhow::{Context, bail};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// A job JSON (the shape a campaign expands to); the flags below override its keys.
    #[arg(long)]
    pub job: Option<PathBuf>,
    #[arg(long, value_enum)]
    pub device: Option<DeviceKind>,
    /// Grains placed by the generation (default: the device's reference count).
    #[arg(long)]
    pub n_part: Option<usize>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Grain density, kg/m^3.
    #[arg(long)]
    pub rho: Option<f64>,
    /// Speed-up factor of the moving wall, or `instant`.
    #[arg(long)]
    pub wall_speed_factor: Option<WallSpeedFactor>,
    /// Absolute time step, s.
    #[arg(long, conflicts_with = "dt_fraction")]
    pub dt: Option<f64>,
    /// Time step as a fraction of t_ref = sqrt(m_min / K_n).
    #[arg(long)]
    pub dt_fraction: Option<f64>,
    /// Generation friction angle, degrees.
    #[arg(long)]
    pub phi_gen: Option<f64>,
    /// Most the moving wall may travel, m (0 keeps the container closed).
    #[arg(long)]
    pub wall_travel: Option<f64>,
    /// Let grains at rest sleep in the collapse (the job's `sleep.enabled`).
    #[arg(long)]
    pub sleep: bool,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Sample cache directory.
    #[arg(long, default_value = ".aor-cache")]
    pub cache: PathBuf,
    /// Generate the sample afresh and store nothing.
    #[arg(long)]
    pub no_cache: bool,
    /// Write VTK frames (member spheres, walls) into this directory.
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Simulated time between two VTK frames, s.
    #[arg(long, default_value_t = 0.05)]
    pub vtk_interval: f64,
    /// Write the end state as a JSON snapshot (`aor-campaign measure` reads it).
    #[arg(long)]
    pub save_state: Option<PathBuf>,
    /// Write the settled sample, as the initial measurements see it, in the same format
    /// (`aor-campaign measure --kind initial` reads it).
    #[arg(long)]
    pub save_sample: Option<PathBuf>,
    /// Folder of the run's checkpoint (`<job key>.ckpt`): a run started again with the same
    /// job goes on from it; Ctrl-C, SIGTERM or SIGUSR1 write one and stop.
    #[arg(long, default_value = ".aor-checkpoints")]
    pub checkpoint_dir: PathBuf,
    #[command(flatten)]
    pub checkpoint: super::executor_args::CheckpointArgs,
}

impl SimulateArgs {
    /// The job file (or a job for `--device`) with the flags applied.
    pub fn job(&self) -> anyhow::Result<Job> {
        let mut job = match (&self.job, self.device) {
            (Some(path), _) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading the job file {}", path.display()))?;
                let folder = path.parent().unwrap_or(std::path::Path::new(""));
                Job::from_json_beside(&text, folder)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
            }
            (None, Some(device)) => Job::new(device),
            (None, None) => bail!("give --device plane-strain|axisymmetric or --job FILE"),
        };
        if let Some(d) = self.device {
            job.device = d;
        }
        if let Some(n) = self.n_part {
            job.n_part = Some(n);
        }
        if let Some(s) = self.seed {
            job.seed = s;
        }
        if let Some(rho) = self.rho {
            job.rho = rho;
        }
        if let Some(f) = self.wall_speed_factor {
            job.wall_speed_factor = f;
        }
        if let Some(dt) = self.dt {
            job.dt = Some(dt);
            job.dt_fraction = None;
        }
        if let Some(f) = self.dt_fraction {
            job.dt_fraction = Some(f);
            job.dt = None;
        }
        if let Some(p) = self.phi_gen {
            job.phi_gen = Some(p);
        }
        if let Some(t) = self.wall_travel {
            job.geometry.wall_travel = Some(t);
        }
        if self.sleep {
            job.sleep.enabled = true;
        }
        Ok(job)
    }
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<ExitCode> {
    let job = args.job()?;
    let stop = StopFlag::default();
    let options = RunOptions {
        cache_dir: (!args.no_cache).then(|| args.cache.clone()),
        progress: std::io::stderr().is_terminal(),
        vtk: args.vtk.clone().map(|d| (d, args.vtk_interval)),
        save_state: args.save_state.clone(),
        save_sample: args.save_sample.clone(),
        checkpoint: Some(Checkpointing {
            dir: args.checkpoint_dir.clone(),
            job_key: job_key(&job.filled().map_err(anyhow::Error::msg)?.0),
            interval_s: args.checkpoint.interval_s()?,
            stop: stop.clone(),
        }),
        record: None,
    };
    crate::campaign::signals::stop_on_signals(stop)?;
    // On a pool of our own, so that the kernel's parallel loops start on a worker thread
    // instead of handing each one over from the main thread (RAYON_NUM_THREADS sets its size).
    let pool = rayon::ThreadPoolBuilder::new().build()?;
    let result = match pool.install(|| run_job(&job, &options)) {
        Ok(r) => r,
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("{e}: the same command goes on from there");
            return Ok(ExitCode::from(130));
        }
        Err(e) => return Err(e.into()),
    };
    if let Some(c) = &options.checkpoint {
        checkpoint::remove(&c.dir, &c.job_key);
    }
    if args.json {
        println!("{}", serde_json::to_string(&result)?);
    } else {
        print_summary(&result);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(r: &RunResult) {
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    println!(
        "{} {} n_part {} seed {}: {:?}",
        r.device.name(),
        r.job.wall_speed_factor,
        r.n_part,
        r.seed,
        r.status
    );
    println!(
        "  dt {:.3e} s ({:.3} t_ref); generation {} steps {:.1} s{}; collapse {} steps {:.3} s simulated in {:.1} s ({:.0} steps/s, Cundall number {:.3e}); measure {:.1} s",
        r.dt,
        r.dt_fraction,
        r.steps_generation,
        r.wall_s_generation,
        if r.sample_from_cache { " (cache)" } else { "" },
        r.steps_collapse,
        r.sim_time_s,
        r.wall_s_collapse,
        r.steps_per_s,
        r.cundall_number,
        r.wall_s_measure
    );
    println!(
        "  grains: {} initial, {} lost, {} remaining",
        r.initial_particles, r.lost_particles, r.remaining_particles
    );
    let m = &r.measurements;
    println!(
        "  AOR {} ± {} deg (JGS {} deg); void ratio initial {} final {}",
        opt(m.aor_deg),
        opt(m.aor_std_deg),
        opt(m.aor_jgs_deg),
        opt(m.void_ratio_initial),
        opt(m.void_ratio_final)
    );
    if let Some(why) = &r.diagnostics.unstable_reason {
        println!("  unstable ({} phase): {why}", r.diagnostics.phase);
    }
    for n in r.notes.iter().chain(&r.warnings) {
        println!("  note: {n}");
    }
}
