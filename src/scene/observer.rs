//! What a phase reports at each check, for progress bars and VTK output.

use crate::dem::World;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Generation,
    Collapse,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Self::Generation => "generation",
            Self::Collapse => "collapse",
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub phase: Phase,
    pub sim_time_s: f64,
    /// Steps of this phase so far.
    pub steps: u64,
    pub grains: usize,
    pub lost: usize,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Simulated time at which the phase can end at the earliest, when known.
    pub earliest_end_s: Option<f64>,
    /// Simulated time at which the phase ends at the latest.
    pub latest_end_s: f64,
}

/// Where a phase's loop stands after a check that did not end it: with the world, all a
/// checkpoint needs to go on from there.
#[derive(Clone, Copy, Debug)]
pub enum PhaseState<'a> {
    /// Generation: the kinetic energy's peak so far, J.
    Generation {
        peak: f64,
    },
    Collapse(&'a super::collapse_state::CollapseState),
}

/// What a phase does after [`Observer::at_check`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Go,
    /// Stop here: the observer kept the state (a checkpoint) to go on from later.
    Stop,
}

/// Called at the start, at every check and at the end of a phase.
pub trait Observer {
    fn observe(&mut self, world: &mut World, progress: &Progress);

    /// Called after every check that did not end the phase, between two blocks of steps.
    fn at_check(&mut self, _world: &World, _state: PhaseState<'_>) -> Flow {
        Flow::Go
    }
}

/// Observes nothing.
pub struct Silent;

impl Observer for Silent {
    fn observe(&mut self, _: &mut World, _: &Progress) {}
}
