//! Charts of the study: a [`Figure`] built from the store or a state file, drawn as PNG or
//! SVG by [`save`].

pub mod figure;
pub mod hist;
pub mod labels;
pub mod param;
pub mod render;
pub mod size;
pub mod stability;
pub mod states;
pub mod subvolume;
pub mod tradeoff;
pub mod window;

pub use figure::{Axis, Figure, Layer, Mark, Panel, Secondary};
pub use render::{save, svg};

use crate::store::{CampaignRow, JobRow, Store};

/// Default size, px: readable when scaled to a journal column.
pub const SIZE: (u32, u32) = (1000, 700);
/// Two stacked panels.
pub const SIZE_TWO: (u32, u32) = (1000, 1150);

/// The campaign's row and its current jobs; an error naming the known campaigns.
pub fn load(store: &Store, name: &str) -> anyhow::Result<(CampaignRow, Vec<JobRow>)> {
    let campaigns = store.campaigns()?;
    let Some(c) = campaigns.iter().find(|c| c.name == name) else {
        let known: Vec<&str> = campaigns.iter().map(|c| c.name.as_str()).collect();
        anyhow::bail!(
            "no campaign \"{name}\" in {}: known campaigns are {}",
            store.path().display(),
            if known.is_empty() {
                "none".into()
            } else {
                known.join(", ")
            }
        );
    };
    Ok((c.clone(), crate::report::job_rows(store, Some(name))?))
}

/// `n + 1` values from `lo` to 1 (window ends, sub-volume factors).
pub fn up_to_one(lo: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| lo + (1.0 - lo) * i as f64 / n.max(1) as f64)
        .collect()
}
