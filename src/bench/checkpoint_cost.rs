//! What a run's checkpoint costs on a world: its size, and the wall time to save the world,
//! encode the file (run state, world, checksum) and write it atomically (temporary name,
//! fsync, rename), as a running job does every `--checkpoint-interval`.

use crate::dem::World;
use crate::run::checkpoint::{Checkpointing, Keeper, RunState, Stage, StopFlag};
use crate::run::{Job, fresh_result};
use crate::scene::DeviceKind;
use std::path::Path;
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct CheckpointCost {
    pub grains: usize,
    pub spheres: usize,
    /// Sphere-pair and sphere-wall contacts touching.
    pub contacts: usize,
    pub bytes: u64,
    /// Wall time of each write, s (one per round).
    pub write_s: Vec<f64>,
    /// Wall time of one step of the world on this thread pool, s.
    pub step_s: f64,
}

/// Writes `rounds` checkpoints of `world` into `dir` and times them; times `steps` steps.
pub fn measure(
    world: &mut World,
    rounds: usize,
    steps: u64,
    dir: &Path,
) -> std::io::Result<CheckpointCost> {
    let job = Job::new(DeviceKind::PlaneStrain)
        .filled()
        .map_err(std::io::Error::other)?
        .0;
    let state = RunState {
        result: fresh_result(&job, Vec::new()),
        stage: Stage::Generation { peak: 1.0 },
        vtk: None,
    };
    let options = Checkpointing {
        dir: dir.to_path_buf(),
        job_key: "0".repeat(64),
        interval_s: 0.0,
        stop: StopFlag::default(),
    };
    let path = options.path();
    let mut keeper = Keeper::new(options);
    world
        .run(1)
        .map_err(|u| std::io::Error::other(u.to_string()))?;
    let t0 = Instant::now();
    world
        .run(steps)
        .map_err(|u| std::io::Error::other(u.to_string()))?;
    let step_s = t0.elapsed().as_secs_f64() / steps.max(1) as f64;
    let mut write_s = Vec::new();
    for _ in 0..rounds.max(1) {
        let t = Instant::now();
        let bytes = world.save_state().map_err(std::io::Error::other)?;
        keeper.write("bench", world.step_count(), &state, &bytes);
        write_s.push(t.elapsed().as_secs_f64());
    }
    let bytes = std::fs::metadata(&path)?.len();
    std::fs::remove_file(&path)?;
    Ok(CheckpointCost {
        grains: world.bodies().len(),
        spheres: world.spheres().len(),
        contacts: world.contacts().count(),
        bytes,
        write_s,
        step_s,
    })
}
