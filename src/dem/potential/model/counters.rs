//! Counters of the potential particles' contact pass since the last reset of the stage
//! timers, for the benchmark of the shape models (`bench models`). They are diagnostics,
//! not state: never saved with the world and in no result. The counts are integer sums, the
//! same on any number of threads; the solver's clock is a wall-clock time.

use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassCounters {
    /// Candidate slots visited, pairs and walls (each slot once a step).
    pub slots: u64,
    /// Slots whose geometry went to the minimax solver: every wall slot, and the pairs
    /// whose bounding spheres overlap. A warm start and its cold retry are one solve.
    pub solves: u64,
    /// The solver's Newton iterations over those solves, retries included.
    pub iterations: u64,
    /// Solves that found the surfaces apart: no contact.
    pub apart: u64,
    /// Rebuilds of the candidate lists of the bounding spheres.
    pub rebuilds: u64,
    /// Time inside the solver, summed over the threads, with the clock on
    /// (`World::set_potential_clock`); zero with it off.
    pub solver_ns: u64,
}

impl std::ops::Add for PassCounters {
    type Output = Self;

    fn add(self, o: Self) -> Self {
        Self {
            slots: self.slots + o.slots,
            solves: self.solves + o.solves,
            iterations: self.iterations + o.iterations,
            apart: self.apart + o.apart,
            rebuilds: self.rebuilds + o.rebuilds,
            solver_ns: self.solver_ns + o.solver_ns,
        }
    }
}

impl PassCounters {
    /// Newton iterations per solve (0 without solves).
    pub fn iterations_per_solve(&self) -> f64 {
        self.iterations as f64 / self.solves.max(1) as f64
    }

    /// The fraction of solves that found no contact (0 without solves).
    pub fn apart_fraction(&self) -> f64 {
        self.apart as f64 / self.solves.max(1) as f64
    }

    pub fn solver_time(&self) -> Duration {
        Duration::from_nanos(self.solver_ns)
    }
}

/// A clock around one solve: reads the time only when on (two reads a solve).
pub(super) struct SolveClock(Option<Instant>);

impl SolveClock {
    pub(super) fn start(on: bool) -> Self {
        Self(on.then(Instant::now))
    }

    /// Nanoseconds since the start (0 when off).
    pub(super) fn stop(self) -> u64 {
        self.0.map_or(0, |t| t.elapsed().as_nanos() as u64)
    }
}
