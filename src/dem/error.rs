//! The kernel's errors.

use serde::Serialize;

/// A run that the kernel refuses to go on with: never a silent NaN, never a measured heap.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[error("unstable at step {step}: {reason}")]
pub struct Unstable {
    pub step: u64,
    pub reason: String,
    /// The largest overlap seen up to the stop, as a fraction of the smaller radius.
    pub peak_overlap: f64,
    /// The energy-balance error at the stop, as a fraction of its scale.
    pub energy_error: f64,
}
