//! The two devices of the study, sample generation and its cache, and the phases of a run
//! with their stopping rules (docs/physics.md#devices, docs/physics.md#run-phases). Knows
//! the kernel, not the store.

pub mod cache;
pub mod collapse;
pub mod collapse_state;
pub mod device;
pub mod generation;
pub mod grain;
pub mod kinetic;
pub mod loss;
pub mod observer;
pub mod sample;
pub mod sizes;
pub mod sleep;
pub mod stability;
pub mod stop;
pub mod walls;

pub use collapse::{
    CollapseOutcome, CollapseState, Interrupted, RunStatus, collapse, empty_run_world, run_world,
};
pub use device::{DeviceGeometry, DeviceKind, Geometry};
pub use generation::{
    GenerationError, GenerationSpec, GenerationStart, generate, generation_height, generation_world,
};
pub use grain::{Grain, GrainSpec, Model};
pub use observer::{Flow, Observer, Phase, PhaseState, Progress, Silent};
pub use sample::{Sample, SampleBody, SettleReport};
pub use sizes::{GrainMix, SizeSpec};
pub use sleep::SleepSpec;
pub use stability::{OverlapRule, StabilityChecks, free_fall_overlap, free_fall_speed};
pub use stop::StopRules;
pub use walls::{Release, Stage, WallDrive, device_walls};

/// Each template's circumscribed radius (`r_clump` of each size class), by template index.
pub fn circumscribed_radii(world: &crate::dem::World) -> Vec<f64> {
    world.templates().iter().map(circumscribed_radius).collect()
}

/// Radius of the sphere about the centre of mass that holds the whole grain (`r_clump`).
pub fn circumscribed_radius(t: &crate::dem::ClumpTemplate) -> f64 {
    t.members
        .iter()
        .map(|m| m.offset.norm() + m.radius)
        .fold(0.0, f64::max)
}
