//! `chart window`: the AOR of a saved state against the fit window's `x~_max / x~_box`,
//! with its StD: where the slope measurement is stable (docs/physics.md#angle-of-repose).

use super::SIZE;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use crate::measure::{MeasureSettings, Snapshot, outer_surface, scan_x_max, x_tilde_box};

/// `fractions`: the `x~_max / x~_box` values; `x~_min` from `settings`.
pub fn figure(
    name: &str,
    snapshot: &Snapshot,
    settings: &MeasureSettings,
    fractions: &[f64],
) -> Figure {
    let points: Vec<(f64, f64)> = outer_surface(snapshot)
        .iter()
        .map(|p| (p.x_tilde, p.y_tilde))
        .collect();
    let x_min = settings.x_min_clump_diameters * snapshot.grain_diameter;
    let scan = scan_x_max(&points, x_min, x_tilde_box(&snapshot.device), fractions);
    let marks: Vec<Mark> = scan
        .iter()
        .filter_map(|e| {
            Some(Mark {
                x: e.x_max_frac,
                y: e.aor_deg?,
                err: e.aor_std_deg,
                label: None,
            })
        })
        .collect();
    let failed: Vec<String> = scan
        .iter()
        .filter(|e| e.aor_deg.is_none())
        .map(|e| format!("{:.3}", e.x_max_frac))
        .collect();
    let n_pts: Vec<usize> = scan
        .iter()
        .filter(|e| e.aor_deg.is_some())
        .map(|e| e.n_points)
        .collect();
    let mut footer = vec![format!(
        "{name}: {} surface points, x~_min = {:.2} d_clump; points per window {}–{}; error bars ±1 StD of the fitted angle",
        points.len(),
        settings.x_min_clump_diameters,
        n_pts.iter().min().unwrap_or(&0),
        n_pts.iter().max().unwrap_or(&0),
    )];
    if !failed.is_empty() {
        footer.push(format!(
            "no angle (too few points or a degenerate fit) at x~_max/x~_box = {}",
            failed.join(", ")
        ));
    }
    Figure {
        title: "AOR against the fit window".into(),
        panels: vec![Panel {
            caption: None,
            x: Axis::linear("window end x~_max / x~_box (–)"),
            y: Axis::linear("angle of repose α (°)"),
            layers: vec![Layer::Marks {
                name: Some("linear fit over [x~_min, x~_max]".into()),
                color: 0,
                marks,
                join: true,
            }],
            legend_low: true,
            secondary: None,
        }],
        footer,
        columns: 1,
        size: SIZE,
    }
}
