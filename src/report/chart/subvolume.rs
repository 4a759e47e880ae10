//! `chart subvolume`: the sub-volume void ratio of a saved state against `C` for several
//! `N_mc`, with the tetrahedra value as a line: below about C = 0.7 the sub-volume method
//! scatters and depends on `N_mc`, near 1 it feels the walls (docs/physics.md#void-ratio).

use super::SIZE;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use crate::measure::{
    MeasureSettings, Snapshot, StateKind, SubVolumeShape, subvolume_void_ratio,
    tetrahedra_void_ratio,
};

pub fn figure(
    name: &str,
    snapshot: &Snapshot,
    kind: StateKind,
    settings: &MeasureSettings,
    cs: &[f64],
    n_mcs: &[usize],
) -> Figure {
    let shape = SubVolumeShape::for_state(&snapshot.device, kind);
    let mut layers = Vec::new();
    let mut errors = Vec::new();
    for (i, &n_mc) in n_mcs.iter().enumerate() {
        let marks = cs
            .iter()
            .filter_map(|&c| {
                match subvolume_void_ratio(&snapshot.bodies, shape, c, n_mc, settings.seed) {
                    Ok(r) => Some(Mark {
                        x: c,
                        y: r.void_ratio,
                        err: Some(r.void_ratio_mc_std),
                        label: None,
                    }),
                    Err(e) => {
                        errors.push(format!("C = {c:.3}, N_mc = {n_mc}: {e}"));
                        None
                    }
                }
            })
            .collect();
        layers.push(Layer::Marks {
            name: Some(format!("sub-volume, N_mc = {n_mc}")),
            color: i,
            marks,
            join: true,
        });
    }
    let (lo, hi) = (
        cs.first().copied().unwrap_or(0.5),
        cs.last().copied().unwrap_or(1.0),
    );
    match tetrahedra_void_ratio(&snapshot.bodies, settings.tet_n_mc, settings.seed) {
        Ok(t) => layers.push(Layer::Curve {
            name: Some(format!(
                "tetrahedra, N_mc = {}: e = {:.4}",
                settings.tet_n_mc, t.void_ratio
            )),
            color: 6,
            points: vec![(lo, t.void_ratio), (hi, t.void_ratio)],
            dashed: true,
        }),
        Err(e) => errors.push(format!("tetrahedra: {e}")),
    }
    let mut footer = vec![format!(
        "{name}: {} grains, {} state ({} sub-volume); error bars ±1 Monte Carlo standard error",
        snapshot.bodies.len(),
        kebab(&kind),
        kebab(&shape)
    )];
    if !errors.is_empty() {
        footer.push(format!("left out: {}", errors.join("; ")));
    }
    Figure {
        title: "void ratio against the sub-volume factor C".into(),
        panels: vec![Panel {
            caption: None,
            x: Axis::linear("sub-volume factor C (–)"),
            y: Axis::linear("void ratio e (–)"),
            layers,
            legend_low: false,
            secondary: None,
        }],
        footer,
        columns: 1,
        size: SIZE,
    }
}

/// A unit enum's serde name (`final`, `half-parallelepiped`).
fn kebab<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
