//! The time step as its list of stages, each a method in its own file; the stage timers
//! are kept here, outside the stages' logic.

use super::World;
use crate::dem::error::Unstable;
use std::time::{Duration, Instant};

/// Wall time per stage of the step (as rapier's counters): where a step's time goes.
#[derive(Clone, Debug, Default)]
pub struct StageTimes {
    pub steps: u64,
    /// Contact-list rebuilds (cell grid, merge of persistent state, adjacency).
    pub broad_phase: Duration,
    /// Sphere–sphere contact law.
    pub pair_law: Duration,
    /// Sphere–wall contact law.
    pub wall_law: Duration,
    /// The potential particles' contact pass: the minimax solves and the contact law (their
    /// lists' rebuild is in `broad_phase`).
    pub potential: Duration,
    /// Gather per body, gravity, damping, leapfrog, wall motion.
    pub integrate: Duration,
    /// Member-sphere poses from body poses.
    pub poses: Duration,
    /// Energy balance and stability checks.
    pub checks: Duration,
}

impl StageTimes {
    /// `(name, share of the total)` for each stage.
    pub fn shares(&self) -> Vec<(&'static str, f64)> {
        let parts = self.seconds();
        let total: f64 = parts.iter().map(|p| p.1).sum();
        parts
            .iter()
            .map(|(n, d)| (*n, d / total.max(f64::MIN_POSITIVE)))
            .collect()
    }

    /// `(name, seconds)` for each stage.
    pub fn seconds(&self) -> [(&'static str, f64); 7] {
        [
            ("broad-phase", self.broad_phase),
            ("pair-law", self.pair_law),
            ("wall-law", self.wall_law),
            ("potential", self.potential),
            ("integrate", self.integrate),
            ("poses", self.poses),
            ("checks", self.checks),
        ]
        .map(|(n, d)| (n, d.as_secs_f64()))
    }
}

/// Laps of the step's stages.
struct Stopwatch(Instant);

impl Stopwatch {
    fn start() -> Self {
        Self(Instant::now())
    }

    /// Time since the last lap.
    fn lap(&mut self) -> Duration {
        let now = Instant::now();
        let d = now - self.0;
        self.0 = now;
        d
    }
}

impl World {
    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), Unstable> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), Unstable> {
        let mut watch = Stopwatch::start();
        self.broad_phase();
        self.stage_times.broad_phase += watch.lap();
        self.wake.resize(self.bodies.len());
        let pairs = self.sphere_pair_pass();
        self.stage_times.pair_law += watch.lap();
        let walls = self.sphere_wall_pass();
        self.stage_times.wall_law += watch.lap();
        self.potential_broad_phase();
        self.stage_times.broad_phase += watch.lap();
        let potential = self.potential_pass();
        self.stage_times.potential += watch.lap();
        self.check_overlap(potential.max(pairs.max(walls)))?;
        self.open_energy_balance();
        self.integrate()?;
        self.move_walls();
        self.sleep_pass();
        self.stage_times.integrate += watch.lap();
        self.update_spheres();
        self.stage_times.poses += watch.lap();
        self.step += 1;
        self.time += self.params.dt;
        self.stage_times.steps += 1;
        if self.step.is_multiple_of(self.params.check_interval.max(1)) {
            self.check_energy()?;
        }
        self.stage_times.checks += watch.lap();
        Ok(())
    }

    /// Wall time spent in each stage of the step since the last reset.
    pub fn stage_times(&self) -> &StageTimes {
        &self.stage_times
    }

    /// Resets the stage timers, and the potential pass's counters with them.
    pub fn reset_stage_times(&mut self) {
        self.stage_times = StageTimes::default();
        if let Some(p) = &mut self.potential {
            p.reset_counters();
        }
    }
}
