//! Which of the study's charts apply to a campaign, drawn as SVG by the chart code; and a
//! run's heap profile with its fits.

use crate::report::chart::{self, Axis, Figure, Layer, Panel};
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

/// (title, SVG) of each chart that applies: the AOR's distribution by device, the AOR and
/// the speed–accuracy trade-off against each varying parameter, the size effect when
/// `n_part` varies, the stability chart when `dt_fraction` does, the final states.
pub fn for_campaign(c: &CampaignRow, rows: &[JobRow]) -> Vec<(String, String)> {
    let by_device = ["device".to_string()];
    let mut figures: Vec<(String, Figure)> = vec![(
        "Angle of repose by device".into(),
        chart::hist::figure(&c.name, rows, &by_device, "aor_deg", None),
    )];
    for x in c.varying.iter().filter(|p| p.as_str() != "device") {
        figures.push((
            format!("Angle of repose against {x}"),
            chart::param::figure(c, rows, x, "aor_deg"),
        ));
        figures.push((
            format!("Wall time against the angle, by {x}"),
            chart::tradeoff::figure(c, rows, x, None, false, "wall_s_total"),
        ));
    }
    if c.varying.iter().any(|p| p == "n_part") {
        let series = crate::report::size_effect::size_series(c, rows);
        figures.push(("Size effect".into(), chart::size::figure(&c.name, &series)));
    }
    if c.varying.iter().any(|p| p == "dt_fraction") {
        figures.push((
            "Stability against the time step".into(),
            chart::stability::figure(c, rows, "dt_fraction", None, "wall_s_total"),
        ));
    }
    figures.push((
        "Final states".into(),
        chart::states::figure(c, rows, &by_device, None),
    ));
    figures
        .into_iter()
        .filter(|(_, f)| has_data(f))
        .filter_map(|(title, f)| match chart::svg(&f) {
            Ok(svg) => Some((title, svg)),
            Err(e) => {
                tracing::warn!("chart {title:?} of {}: {e}", c.name);
                None
            }
        })
        .collect()
}

/// Whether any panel has a point to draw (a campaign without settled runs has none yet).
fn has_data(f: &Figure) -> bool {
    f.panels.iter().flat_map(|p| &p.layers).any(|l| match l {
        Layer::Marks { marks, .. } => !marks.is_empty(),
        Layer::Scatter { points, .. } | Layer::Curve { points, .. } => !points.is_empty(),
        Layer::Bars { bars, .. } => bars.iter().any(|b| b.2 > 0.0),
        Layer::Band { .. } => false,
    })
}

/// The heap's outer-surface points with the linear fit over its window and the quadratic
/// fit, from a result's JSON; `None` without a profile.
pub fn profile(result: &Value) -> Option<Figure> {
    let points: Vec<(f64, f64)> = result
        .get("aor_profile")?
        .as_array()?
        .iter()
        .filter_map(|p| Some((p.get(0)?.as_f64()?, p.get(1)?.as_f64()?)))
        .collect();
    if points.is_empty() {
        return None;
    }
    let num = |v: &Value, k: &str| v.get(k).and_then(Value::as_f64);
    let mut layers = vec![Layer::Scatter {
        name: Some("outer surface".into()),
        color: 0,
        points: points.clone(),
    }];
    let window = result.get("aor_window");
    let (x0, x1) = match window {
        Some(w) => (num(w, "x_min")?, num(w, "x_max")?),
        None => (0.0, points.iter().map(|p| p.0).fold(0.0, f64::max)),
    };
    let along = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=40)
            .map(|i| {
                let x = x0 + (x1 - x0) * i as f64 / 40.0;
                (x, f(x))
            })
            .collect()
    };
    if let Some(l) = result.get("aor_linear").filter(|l| !l.is_null()) {
        let (a, b) = (num(l, "a1")?, num(l, "b1")?);
        let alpha = num(l, "alpha_deg").unwrap_or(f64::NAN);
        layers.push(Layer::Curve {
            name: Some(format!("linear fit: {alpha:.1}°")),
            color: 1,
            points: along(&|x| a * x + b),
            dashed: false,
        });
    }
    if let Some(q) = result.get("aor_quad").filter(|q| !q.is_null()) {
        let (a, b, c) = (num(q, "a2")?, num(q, "b2")?, num(q, "c2")?);
        layers.push(Layer::Curve {
            name: Some("quadratic fit".into()),
            color: 2,
            points: along(&|x| a * x * x + b * x + c),
            dashed: true,
        });
    }
    Some(Figure {
        title: "Heap profile".into(),
        panels: vec![Panel {
            caption: None,
            x: Axis::auto("x~ (m)", points.iter().map(|p| p.0)),
            y: Axis::auto("y~ (m)", points.iter().map(|p| p.1)),
            layers,
            legend_low: false,
            secondary: None,
        }],
        footer: vec![format!(
            "{} surface points; fit window [{x0:.4}, {x1:.4}] m",
            points.len()
        )],
        columns: 1,
        size: chart::SIZE,
    })
}
