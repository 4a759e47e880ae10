//! The reference void ratio (docs/physics.md#void-ratio): bounding box over summed grain volumes.

use super::error::MeasureError;
use super::particles::bodies_aabb;
use super::snapshot::Body;

/// `e = V_box / V_solids - 1` with `V_box` the axis-aligned bounding box of all grains.
/// Meaningful for box-shaped samples only.
pub fn reference_void_ratio(bodies: &[Body]) -> Result<f64, MeasureError> {
    if bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    let solid: f64 = bodies.iter().map(|b| b.volume).sum();
    if solid <= 0.0 {
        return Err(MeasureError::Undefined {
            what: "reference void ratio",
            reason: "the grains have no volume".into(),
        });
    }
    Ok(bodies_aabb(bodies).volume() / solid - 1.0)
}
