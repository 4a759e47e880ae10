//! Charts of the study: a [`Figure`] built from a campaign's rows or a state file, drawn as
//! PNG or SVG by [`save`]; the charts never read the store.

pub mod calibration;
pub mod figure;
pub mod hist;
pub mod labels;
pub mod param;
pub mod render;
pub mod shape;
pub mod size;
pub mod stability;
pub mod states;
pub mod subvolume;
pub mod tradeoff;
pub mod window;

pub use figure::{Axis, Figure, Layer, Mark, Panel, Secondary};
pub use render::{save, svg};

/// Default size, px: readable when scaled to a journal column.
pub const SIZE: (u32, u32) = (1000, 700);
/// Two stacked panels.
pub const SIZE_TWO: (u32, u32) = (1000, 1150);

/// `n + 1` values from `lo` to 1 (window ends, sub-volume factors).
pub fn up_to_one(lo: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| lo + (1.0 - lo) * i as f64 / n.max(1) as f64)
        .collect()
}
