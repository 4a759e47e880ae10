//! The kernel's errors.

use serde::Serialize;

/// A run that the kernel refuses to go on with: never a silent NaN, never a measured heap.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[error("unstable at step {step}: {reason}")]
pub struct Unstable {
    pub step: u64,
    pub reason: String,
}
