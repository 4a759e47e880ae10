//! Why a measurement could not give a value.

use thiserror::Error;

/// A method that cannot measure says why, instead of returning a number.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeasureError {
    #[error(
        "too few points for a {fit} fit: {found} in the window x~ in [{x_min}, {x_max}] m, at least {needed} needed"
    )]
    TooFewPoints {
        fit: &'static str,
        found: usize,
        needed: usize,
        x_min: f64,
        x_max: f64,
    },
    #[error("degenerate {fit} fit: {reason}")]
    DegenerateFit { fit: &'static str, reason: String },
    #[error("no particles in the state")]
    NoParticles,
    #[error("{method}: {reason}")]
    Geometry {
        method: &'static str,
        reason: String,
    },
    #[error("sub-volume factor C = {0} is outside (0.5, 1]")]
    BadSubVolumeFactor(f64),
    #[error("Delaunay tetrahedralisation failed: {0}")]
    Delaunay(String),
    #[error("{what} is not defined: {reason}")]
    Undefined { what: &'static str, reason: String },
}
