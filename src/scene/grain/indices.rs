//! A grain's shape indices as a run records them (docs/physics.md#shape-indices): convexity
//! and true sphericity of the union or the potential particle, and the minimal bounding
//! box's elongation, flatness and aspect ratio.

use crate::dem::ClumpTemplate;
use crate::dem::potential::PotentialGrain;
use crate::dem::shape_indices::ShapeIndices;
use crate::dem::shape_metrics::ShapeMetrics;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GrainIndices {
    pub convexity: f64,
    pub sphericity: f64,
    /// Sides of the minimal bounding box, L >= I >= S, m.
    pub box_dims: [f64; 3],
    pub elongation: f64,
    pub flatness: f64,
    pub aspect_ratio: f64,
}

impl GrainIndices {
    pub fn of_clump(t: &ClumpTemplate) -> Result<Self, String> {
        let m = ShapeMetrics::of(t)?;
        Ok(Self::with_box(
            m.convexity.min(1.0),
            m.sphericity,
            ShapeIndices::of_clump(t),
        ))
    }

    /// A potential particle is convex by construction.
    pub fn of_potential(g: &PotentialGrain) -> Self {
        Self::with_box(1.0, g.mass.sphericity, ShapeIndices::of_potential(g))
    }

    fn with_box(convexity: f64, sphericity: f64, b: ShapeIndices) -> Self {
        Self {
            convexity,
            sphericity,
            box_dims: b.box_dims,
            elongation: b.elongation,
            flatness: b.flatness,
            aspect_ratio: b.aspect_ratio,
        }
    }
}
