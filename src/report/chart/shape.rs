//! `chart shape`: what the grain's shape does to the heap. One row of panels per shape
//! index that varies over the campaign, one column per metric (the AOR by the slice fit
//! and by the JGS method, the final void ratio); each point a grain's mean ± 1 std over
//! its settled runs, one series per device, the study's grain labelled; the footer gives
//! the runs per grain and each device's R² of the least squares on the indices drawn.

use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::label;
use crate::report::grains::{INDICES, by_grain};
use crate::report::series::{LeftOut, left_out, metric, settled_summary, split_rows};
use crate::report::shape_regression::regress;
use crate::store::{CampaignRow, JobRow};

/// The columns of panels, with the short names the footer uses.
pub const METRICS: [(&str, &str); 3] = [
    ("aor_deg", "α"),
    ("aor_jgs_deg", "α_JGS"),
    ("void_ratio_final", "e"),
];

/// Height of one row of panels, and what the title and footer take, px.
const ROW: u32 = 400;
const MARGIN: u32 = 260;

pub fn figure(campaign: &CampaignRow, rows: &[JobRow]) -> Figure {
    let devices = split_rows(rows, &["device".to_string()]);
    let settled: Vec<&JobRow> = rows.iter().filter(|r| r.settled()).collect();
    let (drawn, constant) = varying_indices(&settled);
    let mut panels = Vec::new();
    for index in &drawn {
        for (m, _) in METRICS {
            let layers = devices
                .iter()
                .enumerate()
                .map(|(i, (device, runs))| Layer::Marks {
                    name: Some(device.clone()),
                    color: i,
                    marks: grain_marks(runs, index, m),
                    join: false,
                })
                .collect();
            panels.push(Panel {
                caption: None,
                x: Axis::linear(label(index)),
                y: Axis::linear(label(m)),
                layers,
                legend_low: false,
                secondary: None,
            });
        }
    }
    let mut left = LeftOut::default();
    for (_, runs) in &devices {
        left.absorb(&left_out(runs));
    }
    let mut footer = vec![format!(
        "campaign {}: each point a grain's mean ± 1 std over its settled runs; labelled: the study's grain; {}",
        campaign.name,
        left.describe()
    )];
    footer.push(runs_per_grain(&devices));
    if !constant.is_empty() {
        footer.push(format!(
            "not drawn, constant over the campaign: {}",
            constant.join(", ")
        ));
    }
    footer.extend(r2_lines(rows, &drawn));
    Figure {
        title: "the heap against the grain's shape".into(),
        panels,
        footer,
        columns: METRICS.len(),
        size: (
            1000 * METRICS.len() as u32,
            ROW * drawn.len().max(1) as u32 + MARGIN,
        ),
    }
}

/// The indices that vary over the settled runs, and the others as `name = value` (or
/// `name: no value`).
fn varying_indices(settled: &[&JobRow]) -> (Vec<String>, Vec<String>) {
    let (mut drawn, mut constant) = (Vec::new(), Vec::new());
    for index in INDICES {
        let v: Vec<f64> = settled.iter().filter_map(|r| metric(r, index)).collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        if v.is_empty() {
            constant.push(format!("{index}: no value"));
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
            constant.push(format!("{index} = {lo}"));
        } else {
            drawn.push(index.to_string());
        }
    }
    (drawn, constant)
}

/// One mark per grain with settled runs: its index against its metric's mean ± std, the
/// study's grain labelled with its name.
fn grain_marks(runs: &[&JobRow], index: &str, m: &str) -> Vec<Mark> {
    let settled: Vec<&JobRow> = runs.iter().copied().filter(|r| r.settled()).collect();
    by_grain(&settled)
        .iter()
        .filter_map(|g| {
            let s = settled_summary(&g.runs, m)?;
            Some(Mark {
                x: g.value(index)?,
                y: s.mean,
                err: s.std,
                label: g.is_study().then(|| g.name.clone()),
            })
        })
        .collect()
}

/// "settled runs per grain: plane-strain: jgs-tetra 8, sphere 7; axisymmetric: ...".
fn runs_per_grain(devices: &[(String, Vec<&JobRow>)]) -> String {
    let parts: Vec<String> = devices
        .iter()
        .map(|(device, runs)| {
            let settled: Vec<&JobRow> = runs.iter().copied().filter(|r| r.settled()).collect();
            let each: Vec<String> = by_grain(&settled)
                .iter()
                .map(|g| format!("{} {}", g.label, g.runs.len()))
                .collect();
            format!(
                "{device}: {}",
                if each.is_empty() {
                    "none".into()
                } else {
                    each.join(", ")
                }
            )
        })
        .collect();
    format!("settled runs per grain: {}", parts.join("; "))
}

/// Per metric, each device's R² (and leave-one-grain-out RMS) of the least squares on the
/// drawn indices, or why there is none.
fn r2_lines(rows: &[JobRow], drawn: &[String]) -> Vec<String> {
    if drawn.is_empty() {
        return vec!["no shape index varies: no regression".into()];
    }
    let on = drawn
        .iter()
        .map(|i| i.trim_start_matches("grain_"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut out = vec![format!(
        "least squares on {on} with an intercept, per device: R² (leave-one-grain-out RMS error)"
    )];
    for (m, short) in METRICS {
        let line = match regress(rows, &["device".to_string()], &[m.to_string()], drawn) {
            Err(e) => format!("{short}: {e}"),
            Ok(list) => {
                let parts: Vec<String> = list
                    .iter()
                    .map(|s| match (&s.fit, s.logo.as_ref().and_then(|l| l.rms)) {
                        (Some(f), Some(rms)) => {
                            format!("{} R² = {:.3} ({rms:.3})", s.group, f.r2)
                        }
                        (Some(f), None) => format!("{} R² = {:.3}", s.group, f.r2),
                        (None, _) => format!(
                            "{}: no fit ({} runs; report --regress says why)",
                            s.group, s.runs
                        ),
                    })
                    .collect();
                format!("{short}: {}", parts.join(", "))
            }
        };
        out.push(line);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn each_grain_is_one_mark_and_the_study_grain_is_labelled() {
        // Three grains x two seeds on one device; flatness constant; one run not settled.
        let grains = [
            ("jgs-tetra", 0.8, 0.7),
            ("sphere", 1.0, 1.0),
            ("g", 0.9, 0.6),
        ];
        let mut rows = Vec::new();
        for (i, (name, c, s)) in grains.iter().cycle().take(7).enumerate() {
            rows.push(crate::report::series::test_row(
                i as i64,
                json!({ "device": "plane-strain" }),
                json!({ "status": if i == 6 { "not_settled" } else { "settled" },
                        "grain_name": name, "grain_hash": format!("#{name}"),
                        "grain_convexity": c, "grain_sphericity": s, "grain_elongation": 0.5 * s + c,
                        "grain_flatness": 0.8, "aor_deg": 30.0 + 5.0 * c + i as f64 * 0.01,
                        "aor_jgs_deg": 32.0 + s, "void_ratio_final": 0.7 }),
            ));
        }
        let c = CampaignRow {
            name: "shape".into(),
            description: String::new(),
            file_path: String::new(),
            varying: vec![],
        };
        let fig = figure(&c, &rows);
        assert_eq!(
            (fig.columns, fig.panels.len()),
            (3, 9),
            "three indices drawn"
        );
        assert_eq!(fig.size, (3000, 3 * ROW + MARGIN));
        let Layer::Marks { marks, .. } = &fig.panels[0].layers[0] else {
            panic!("marks")
        };
        let got: Vec<(f64, Option<&str>)> =
            marks.iter().map(|m| (m.x, m.label.as_deref())).collect();
        assert_eq!(got, [(0.8, Some("jgs-tetra")), (1.0, None), (0.9, None)]);
        // jgs-tetra: runs 0 and 3 (the not-settled run 6 is left out).
        assert!((marks[0].y - (34.0 + 0.015)).abs() < 1e-12);
        assert!((marks[0].err.unwrap() - 0.03 / 2f64.sqrt()).abs() < 1e-12);
        let footer = fig.footer.join("\n");
        assert!(footer.contains("not drawn, constant over the campaign: grain_flatness = 0.8"));
        assert!(
            footer.contains("plane-strain: jgs-tetra 2, sphere 2, g 2"),
            "{footer}"
        );
        assert!(footer.contains("left out: 1 not settled"), "{footer}");
        // Three grains and four coefficients: no fit, said per metric.
        assert!(
            footer.contains("α: plane-strain: no fit (6 runs;"),
            "{footer}"
        );
    }
}
