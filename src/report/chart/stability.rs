//! `chart stability`: where a speed-up (the time step) starts to fail. One column per
//! series (device): the share of runs that ended unstable or unsettled, with their reasons
//! counted, and the cost per settled run on the right-hand axis; then the AOR (both
//! methods), lost grains, Z and e_final (mean ± std) against the parameter, each with the
//! smallest value's spread as the reference band.

use super::figure::{Axis, Figure, Layer, Mark, Panel, Secondary};
use super::labels::{label, name};
use crate::report::series::{
    LeftOut, by_value, describe_n, series_params, settled_summary, split_rows,
};
use crate::report::stats::Summary;
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

/// Per-panel metrics below the stability panel; the AOR panel holds both methods.
const METRICS: [&[&str]; 4] = [
    &["aor_deg", "aor_jgs_deg"],
    &["lost_particles"],
    &["coordination_final"],
    &["void_ratio_final"],
];

/// Height of one row of panels, px.
const ROW: u32 = 380;

/// "energy" for the energy-balance check, "overlap" for the overlap limit, else "other".
fn unstable_kind(row: &JobRow) -> &'static str {
    let reason = row
        .result
        .get("diagnostics")
        .and_then(|d| d.get("unstable_reason"))
        .and_then(Value::as_str)
        .unwrap_or("");
    if reason.contains("energy") {
        "energy"
    } else if reason.contains("overlap") {
        "overlap"
    } else {
        "other"
    }
}

/// The runs at one parameter value.
type Step<'a> = (f64, Vec<&'a JobRow>);

/// Reasons a finished run did not settle, in the order drawn.
const REASONS: [&str; 4] = ["energy", "overlap", "other", "not settled"];

/// Finished runs at one step: how many, and how many ended for each of [`REASONS`].
fn failures(runs: &[&JobRow]) -> (usize, [usize; 4]) {
    let mut counts = [0; 4];
    let mut done = 0;
    for r in runs.iter().filter(|r| r.state == "done") {
        done += 1;
        let kind = match r.result.get("status").and_then(Value::as_str) {
            Some("settled") => continue,
            Some("unstable") => unstable_kind(r),
            _ => "not settled",
        };
        if let Some(i) = REASONS.iter().position(|k| *k == kind) {
            counts[i] += 1;
        }
    }
    (done, counts)
}

/// The share of runs ending for each reason present, against the parameter: marks for the
/// campaign, dashed lines for `relaxed` (the same steps with a check switched off).
fn failure_layers(steps: &[Step], relaxed: Option<&[Step]>) -> Vec<Layer> {
    let shares = |steps: &[Step], i: usize| -> Vec<(f64, f64)> {
        steps
            .iter()
            .filter_map(|s| {
                let (done, counts) = failures(&s.1);
                (done > 0).then(|| (s.0, counts[i] as f64 / done as f64))
            })
            .collect()
    };
    let present = |steps: &[Step], i: usize| shares(steps, i).iter().any(|p| p.1 > 0.0);
    let marks = |steps: &[Step], i: usize| -> Vec<Mark> {
        shares(steps, i)
            .into_iter()
            .map(|(x, y)| Mark {
                x,
                y,
                err: None,
                label: None,
            })
            .collect()
    };
    let mut layers = Vec::new();
    let none =
        (0..REASONS.len()).all(|i| !present(steps, i) && !relaxed.is_some_and(|r| present(r, i)));
    if none {
        layers.push(Layer::Marks {
            name: Some("every run settled".into()),
            color: 2,
            marks: marks(steps, 0),
            join: true,
        });
    }
    for (i, reason) in REASONS.iter().enumerate() {
        let color = [1, 3, 6, 4][i];
        if present(steps, i) {
            layers.push(Layer::Marks {
                name: Some(format!("ended: {reason}")),
                color,
                marks: marks(steps, i),
                join: true,
            });
        }
        if let Some(r) = relaxed.filter(|r| present(r, i)) {
            layers.push(Layer::Curve {
                name: Some(format!("check relaxed, ended: {reason}")),
                color,
                points: shares(r, i),
                dashed: true,
            });
        }
    }
    layers
}

fn stability_panel(
    caption: &str,
    steps: &[Step],
    relaxed: Option<&[Step]>,
    x_axis: &Axis,
    cost_column: &str,
) -> Panel {
    let cost: Vec<Mark> = steps
        .iter()
        .filter_map(|s| {
            Some(Mark {
                x: s.0,
                y: settled_summary(&s.1, cost_column)?.mean,
                err: None,
                label: None,
            })
        })
        .collect();
    let costs: Vec<f64> = cost.iter().map(|m| m.y).collect();
    Panel {
        caption: Some(caption.to_string()),
        x: x_axis.clone(),
        y: Axis::linear("share of runs not settled (–)").spanning(0.0, 1.0),
        layers: failure_layers(steps, relaxed),
        legend_low: false,
        secondary: Some(Secondary {
            y: Axis::auto(label(cost_column), costs),
            layers: vec![Layer::Marks {
                name: Some(format!("{}, mean of the settled runs", name(cost_column))),
                color: 7,
                marks: cost,
                join: true,
            }],
        }),
    }
}

fn metric_panel(metrics: &[&str], steps: &[Step], x_axis: &Axis, ns: &mut Vec<usize>) -> Panel {
    let mut layers = Vec::new();
    let mut bands = Vec::new();
    for (i, m) in metrics.iter().enumerate() {
        let points: Vec<(f64, Summary)> = steps
            .iter()
            .filter_map(|s| Some((s.0, settled_summary(&s.1, m)?)))
            .collect();
        if let Some((_, r)) = points.first() {
            let spread = r.std.unwrap_or(0.0);
            bands.push(Layer::Band {
                name: Some(format!("{}: smallest step ± 1 std", short_name(m))),
                color: i,
                lo: r.mean - spread,
                hi: r.mean + spread,
            });
        }
        ns.extend(points.iter().map(|p| p.1.n));
        layers.push(Layer::Marks {
            name: (metrics.len() > 1).then(|| short_name(m).to_string()),
            color: i,
            marks: points
                .iter()
                .map(|(x, s)| Mark {
                    x: *x,
                    y: s.mean,
                    err: s.std,
                    label: None,
                })
                .collect(),
            join: true,
        });
    }
    bands.extend(layers);
    let y = if metrics.len() > 1 {
        "AOR α (°)".to_string()
    } else {
        label(metrics[0])
    };
    Panel {
        caption: None,
        x: x_axis.clone(),
        y: Axis::linear(y),
        layers: bands,
        legend_low: false,
        secondary: None,
    }
}

fn short_name(m: &str) -> &str {
    match m {
        "aor_deg" => "slice fit",
        "aor_jgs_deg" => "JGS method",
        other => other,
    }
}

/// `relaxed`: the runs of a campaign of the same series with a stability check relaxed,
/// drawn dashed in the first row.
pub fn figure(
    campaign: &CampaignRow,
    rows: &[JobRow],
    x: &str,
    relaxed: Option<&[JobRow]>,
    cost: &str,
) -> Figure {
    let by = series_params(campaign, &[x]);
    let groups = split_rows(rows, &by);
    let relaxed_groups = relaxed.map(|r| split_rows(r, &by)).unwrap_or_default();
    let x_axis = Axis::linear(label(x));
    let mut panels: Vec<Vec<Panel>> = Vec::new();
    let mut ns = Vec::new();
    let mut left = LeftOut::default();
    for (name, runs) in &groups {
        let steps = by_value(runs, x);
        let x_axis = match (steps.first(), steps.last()) {
            (Some(a), Some(b)) => x_axis.clone().spanning(a.0, b.0),
            _ => x_axis.clone(),
        };
        left.absorb(&crate::report::series::left_out(runs));
        let relaxed_steps = relaxed_groups
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, r)| by_value(r, x));
        let mut column = vec![stability_panel(
            name,
            &steps,
            relaxed_steps.as_deref(),
            &x_axis,
            cost,
        )];
        for m in METRICS {
            column.push(metric_panel(m, &steps, &x_axis, &mut ns));
        }
        panels.push(column);
    }
    let columns = panels.len().max(1);
    // Row by row: each column is one series.
    let rows_n = panels.first().map_or(0, Vec::len);
    let mut ordered = Vec::new();
    for i in 0..rows_n {
        for col in &mut panels {
            ordered.push(col[i].clone());
        }
    }
    Figure {
        title: format!("stability and accuracy against {x}"),
        panels: ordered,
        footer: vec![format!(
            "campaign {}{}: {}; error bars ±1 std of the settled runs; bands: the smallest {x}'s mean ± 1 std; not counted in the means: {}",
            campaign.name,
            if relaxed.is_some() {
                " (dashed: the relaxed campaign's runs)"
            } else {
                ""
            },
            describe_n(ns),
            left.describe().trim_start_matches("left out: ")
        )],
        columns,
        size: (1000 * columns as u32, ROW * rows_n.max(1) as u32 + 120),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn run(id: i64, dt: f64, status: &str, reason: Option<&str>) -> JobRow {
        crate::report::series::test_row(
            id,
            json!({ "device": "plane-strain", "dt_fraction": dt }),
            json!({
                "status": status,
                "aor_deg": 36.0 + id as f64 % 3.0,
                "wall_s_total": 1.0 / dt,
                "diagnostics": { "unstable_reason": reason },
            }),
        )
    }

    #[test]
    fn failures_are_counted_by_reason_with_the_cost_beside() {
        let energy = Some("energy grew 2.6 J beyond the balance (energy scale 23.6 J)");
        let overlap = Some("overlap 0.316 of the smaller radius at body 3 (limit 0.3)");
        let rows = vec![
            run(1, 0.1, "settled", None),
            run(2, 0.1, "settled", None),
            run(3, 0.6, "unstable", energy),
            run(4, 0.6, "settled", None),
            run(5, 1.0, "unstable", overlap),
            run(6, 1.0, "not_settled", None),
        ];
        let c = CampaignRow {
            name: "c".into(),
            description: String::new(),
            file_path: String::new(),
            varying: vec!["dt_fraction".into()],
        };
        let fig = figure(&c, &rows, "dt_fraction", None, "wall_s_total");
        assert_eq!((fig.columns, fig.panels.len()), (1, 5));
        let share = |name: &str| -> Vec<(f64, f64)> {
            fig.panels[0]
                .layers
                .iter()
                .find(|l| l.name() == Some(name))
                .map(|l| match l {
                    Layer::Marks { marks, .. } => marks.iter().map(|m| (m.x, m.y)).collect(),
                    _ => panic!("marks"),
                })
                .unwrap_or_else(|| panic!("no layer {name}"))
        };
        assert_eq!(share("ended: energy"), [(0.1, 0.0), (0.6, 0.5), (1.0, 0.0)]);
        assert_eq!(
            share("ended: overlap"),
            [(0.1, 0.0), (0.6, 0.0), (1.0, 0.5)]
        );
        assert_eq!(
            share("ended: not settled"),
            [(0.1, 0.0), (0.6, 0.0), (1.0, 0.5)]
        );
        let Some(Secondary { layers, .. }) = &fig.panels[0].secondary else {
            panic!("a cost axis")
        };
        // The settled runs' cost: 10 s at 0.1, 1/0.6 s at 0.6, none at 1.0.
        let Layer::Marks { marks, .. } = &layers[0] else {
            panic!("marks")
        };
        assert_eq!(marks.len(), 2);
        assert!((marks[0].y - 10.0).abs() < 1e-9);
        // The AOR panel's reference band is the smallest step's mean ± std (37.5 ± 0.707).
        let band = fig.panels[1]
            .layers
            .iter()
            .find_map(|l| match l {
                Layer::Band { lo, hi, .. } => Some((*lo, *hi)),
                _ => None,
            })
            .unwrap();
        assert!((band.0 - (37.5 - 0.5f64.sqrt())).abs() < 1e-9, "{band:?}");
    }
}
