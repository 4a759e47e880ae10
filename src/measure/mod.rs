//! Measurements of a state (method.md §5), on a plain [`Snapshot`].
pub mod snapshot;
pub use snapshot::Snapshot;
