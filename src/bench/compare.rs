//! Side-by-side speed against the reference codes on the same scene (`bench compare`):
//! LAMMPS on the dense packing of 2,150 clumps (`benches/reference/lammps/in.clumps`), YADE
//! on the study's plane-strain test (`benches/reference/yade/plane_strain.py`), and ours on
//! both, alternately, so that the ratios come from one run on one machine. The reference
//! scenes ship with the repository; [`default_reference`] finds them, and [`preflight`]
//! checks that the programs and scenes a comparison needs are there before anything runs.

use super::Lattice;
use crate::dem::{
    ClumpTemplate, ContactModel, DampingRecipe, Distribution, Params, Unstable, World,
    walls::open_box,
};
use crate::run::{Job, RunOptions, RunResult, WallSpeedFactor, run_job};
use crate::scene::DeviceKind;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The reference scenes' folder, relative to the repository's root (and so to the current
/// folder when the program runs from there).
pub const REFERENCE_DIR: &str = "benches/reference";
/// The same folder in the source tree the program was built from.
pub const BUILT_IN_REFERENCE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/reference");
/// The files of `<reference>/yade/` that a comparison runs.
pub const YADE_FILES: [&str; 1] = ["plane_strain.py"];
/// The files of `<reference>/lammps/` that a comparison runs.
pub const LAMMPS_FILES: [&str; 2] = ["in.clumps", "tetra4.mol"];

/// The default reference folder: `benches/reference` under the current folder when it is
/// there, else the one in the source tree the program was built from.
pub fn default_reference() -> PathBuf {
    let here = Path::new(REFERENCE_DIR);
    if here.is_dir() {
        here.to_path_buf()
    } else {
        PathBuf::from(BUILT_IN_REFERENCE_DIR)
    }
}

/// Checks, before anything runs, that the programs (`yade`, `lmp`) and the reference scenes
/// a comparison needs are there; the error lists every one that is missing and how to get
/// it. `explicit` says whether the folder was given with `--reference`.
pub fn preflight(reference: &Path, explicit: bool, yade: bool, lammps: bool) -> anyhow::Result<()> {
    let mut missing = Vec::new();
    let codes = [
        (yade, "yade", "yade", "--skip-yade", "yade", &YADE_FILES[..]),
        (
            lammps,
            "lmp",
            "lammps",
            "--skip-lammps",
            "lammps",
            &LAMMPS_FILES[..],
        ),
    ];
    for (wanted, program, package, skip, dir, files) in codes {
        if !wanted {
            continue;
        }
        if which::which(program).is_err() {
            missing.push(format!(
                "{program} not found on PATH: install it with `apt-get install {package}` \
                 (or pass {skip})"
            ));
        }
        for f in files {
            let path = reference.join(dir).join(f);
            if !path.is_file() {
                let whose = if explicit {
                    "under --reference"
                } else {
                    "in the default reference folder"
                };
                missing.push(format!(
                    "reference scene {} not found ({whose}): pass --reference DIR, a folder \
                     holding {dir}/{f} (the repository's {REFERENCE_DIR}), or {skip}",
                    path.display()
                ));
            }
        }
    }
    if missing.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("bench compare cannot start:\n  {}", missing.join("\n  "))
    }
}

/// Spheres in the reference packing (2,150 clumps of 4).
pub const REFERENCE_SPHERES: f64 = 8600.0;
/// LAMMPS's time step in `in.clumps`, s.
const LAMMPS_DT: f64 = 7.3e-5;

/// The LAMMPS packing rebuilt in our kernel: 2,150 grains on a simple-cubic lattice of
/// 10.5 mm in a 0.1 x 0.1 m box, fixed friction 35.5° / 27.2°, e_n 0.8 by the damping ratio
/// (LAMMPS's `damping mass_velocity`), dt 7.3e-5 s, a 1 mm skin; settled with local damping,
/// which is then switched off as LAMMPS's temporary viscous damping is.
pub fn lammps_packing(seed: u64) -> Result<World, Unstable> {
    let mut contact = ContactModel::fixed(58_250.0, 0.37, 35.5, 27.2, 0.8);
    contact.damping = DampingRecipe::Ratio;
    let template = ClumpTemplate::jgs_tetra();
    let r_min = template.min_radius();
    let params = Params {
        dt: LAMMPS_DT,
        seed,
        contact,
        local_damping: 0.4,
        skin_fraction: 1e-3 / r_min,
        ..Params::default()
    };
    let mut w = World::new(params, vec![template]);
    for wall in open_box(0.1) {
        w.add_wall(wall);
    }
    Lattice {
        per_side: 9,
        spacing: 0.0105,
        z0: 0.0,
        jitter: 0.0,
        speed: 0.0,
    }
    .fill(&mut w, 2150, 10_000.0, seed);
    let mut peak: f64 = 0.0;
    while w.time() < 3.0 {
        w.run(500)?;
        let ke = w.energy().kinetic();
        peak = peak.max(ke);
        if w.time() > 0.3 && ke < 1e-7 * peak {
            break;
        }
    }
    w.set_local_damping(0.0);
    Ok(w)
}

/// Sphere-steps per second of `steps` steps of `world` on one thread.
pub fn ours_static(world: &mut World, steps: u64) -> Result<f64, Unstable> {
    super::time_steps(world, steps, 1)
}

/// LAMMPS on `in.clumps` (one timed run of 2,000 steps): sphere-steps per second.
pub fn lammps_static(lammps_dir: &Path, work: &Path) -> anyhow::Result<f64> {
    for f in ["in.clumps", "tetra4.mol"] {
        std::fs::copy(lammps_dir.join(f), work.join(f))?;
    }
    let out = Command::new("lmp")
        .current_dir(work)
        .env("OMP_NUM_THREADS", "1")
        .args([
            "-in",
            "in.clumps",
            "-var",
            "PAIR",
            "granular",
            "-var",
            "NREP",
            "1",
        ])
        .args(["-var", "DIAG", "0", "-log", "log.clumps"])
        .output()
        .map_err(|e| anyhow::anyhow!("cannot run `lmp` (apt-get install lammps): {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let timed = text
        .split("TIMING RUN")
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("LAMMPS printed no TIMING RUN (exit {})", out.status))?;
    // "Loop time of 4.17 on 1 procs for 2000 steps with 8600 atoms"
    let line = timed
        .lines()
        .find(|l| l.starts_with("Loop time of"))
        .ok_or_else(|| anyhow::anyhow!("no `Loop time` line after TIMING RUN"))?;
    let words: Vec<&str> = line.split_whitespace().collect();
    let seconds: f64 = words[3].parse()?;
    let steps: f64 = words[8].parse()?;
    let atoms: f64 = words[11].parse()?;
    Ok(atoms * steps / seconds)
}

/// YADE's plane-strain script (instant release): its `RESULT` object.
pub fn yade_run(yade_dir: &Path, work: &Path, seed: u64) -> anyhow::Result<serde_json::Value> {
    let out = Command::new("yade")
        .current_dir(work)
        .envs([
            ("N", "2150"),
            ("MODE", "instant"),
            ("RHO", "10000"),
            ("DEPTH", "0.10"),
            ("CHECK", "1000"),
        ])
        .env("SEED", seed.to_string())
        .args(["-j1", "-n", "-x"])
        .arg(yade_dir.join("plane_strain.py"))
        .output()
        .map_err(|e| anyhow::anyhow!("cannot run `yade` (apt-get install yade): {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("RESULT "))
        .ok_or_else(|| {
            let err = String::from_utf8_lossy(&out.stderr);
            let tail: Vec<&str> = err.lines().rev().take(5).collect();
            anyhow::anyhow!(
                "YADE printed no RESULT line (exit {}): {}",
                out.status,
                tail.join(" | ")
            )
        })?;
    Ok(serde_json::from_str(line)?)
}

/// Our plane-strain run set as the YADE script is (its README): fixed contact properties,
/// `c_n` by the damping ratio, dt `0.5 sqrt(m_sphere/K_n)` = 0.306 t_ref, instant release,
/// deposition with the run's friction and local damping 0.2, checks every 1,000 steps,
/// grains lost past `L + 1 cm`, side walls reaching 1 cm past the ridge, a 2 mm ridge
/// block (campaigns/
/// yade-compare.json is the same job).
pub fn yade_like_job(seed: u64) -> Job {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.seed = seed;
    job.rho = 10_000.0;
    job.n_part = Some(2150);
    job.wall_speed_factor = WallSpeedFactor::Instant;
    job.dt_fraction = Some(0.306);
    job.contact.phi_pp = Distribution::Fixed(35.5);
    job.contact.phi_pw = Distribution::Fixed(27.2);
    job.contact.e_n_pp = Distribution::Fixed(0.8);
    job.contact.e_n_pw = Distribution::Fixed(0.8);
    job.contact.damping = DampingRecipe::Ratio;
    job.stop.generation_damping = 0.2;
    job.stop.check_interval_steps = 1000;
    // YADE's script measures the angle, the lost grains and Z; the tetrahedra void ratio
    // (a Delaunay triangulation of the heap) is not asked for, so not computed.
    job.measure.tetrahedra = false;
    // Its loss line at L + 1 cm, its side walls reaching 1 cm past the ridge, its ridge a
    // 2 mm block.
    job.geometry.loss_margin = Some(0.01);
    job.geometry.side_wall_extension = Some(0.01);
    job.geometry.ridge_thickness = Some(0.002);
    job
}

/// One full run of ours with fresh generation (no cache), on one thread.
pub fn ours_run(seed: u64) -> anyhow::Result<(RunResult, f64)> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let job = yade_like_job(seed);
    let t0 = Instant::now();
    let result = pool.install(|| run_job(&job, &RunOptions::default()))?;
    Ok((result, t0.elapsed().as_secs_f64()))
}

/// Median of a sample (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}
