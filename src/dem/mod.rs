//! The DEM kernel: rigid clumps of spheres (docs/physics.md#the-grain) with the study's
//! contact law (docs/physics.md#contact-law). No I/O: files, databases and campaigns live
//! elsewhere.

pub mod bodies;
pub mod contact;
pub mod energy;
pub mod error;
pub mod min_box;
pub mod neighbors;
pub mod packing_scene;
pub mod params;
mod pieces;
pub mod potential;
pub mod quota;
mod rows;
pub mod shape;
pub mod shape_indices;
pub mod shape_metrics;
pub mod split;
pub mod walls;
pub mod world;

pub use bodies::{Bodies, Spheres};
pub use contact::distribution::Distribution;
pub use contact::linear::{
    ContactProps, DampingRecipe, damping_for_restitution, restitution_of_damping,
};
pub use contact::material::{ContactModel, SurfacePair};
pub use energy::EnergyReport;
pub use error::Unstable;
pub use shape::{ClumpTemplate, MemberSphere};
pub use walls::{Wall, WallShape};
pub use world::{
    ContactView, Params, Partner, RemovedBody, SLEEP_PASS_INTERVAL, SleepRule, SleepStats,
    StageTimes, World,
};
