//! Which shape model a scene's grains use: the four-sphere clump (docs/physics.md#the-grain)
//! or the potential particle of the same grain (docs/physics.md#the-potential-particle).
//! Everything else in a scene is shared.

use crate::dem::potential::{PotentialGrain, PotentialShape};
use crate::dem::{ClumpTemplate, Params, World};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GrainModel {
    #[default]
    Clump,
    Potential,
}

impl GrainModel {
    /// The template of the world's bodies (for a potential particle: its tracking points
    /// and mass properties).
    pub fn template(self) -> ClumpTemplate {
        match self {
            Self::Clump => ClumpTemplate::jgs_tetra(),
            Self::Potential => PotentialGrain::jgs_tetra_pp().template,
        }
    }

    /// The radius an overlap is measured against (`Worst::ratio`): the smallest member
    /// sphere's of a clump, the rounding radius `r` of a potential particle.
    pub fn contact_radius(self) -> f64 {
        match self {
            Self::Clump => ClumpTemplate::jgs_tetra()
                .members
                .iter()
                .map(|m| m.radius)
                .fold(f64::INFINITY, f64::min),
            Self::Potential => PotentialShape::jgs_tetra_pp().r,
        }
    }

    /// An empty world of this model's grain (template 0).
    pub fn world(self, params: Params) -> World {
        match self {
            Self::Clump => World::new(params, vec![ClumpTemplate::jgs_tetra()]),
            Self::Potential => World::potential(params, vec![PotentialGrain::jgs_tetra_pp()]),
        }
    }
}
