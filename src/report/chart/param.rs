//! `chart param`: a metric (mean ± one standard deviation) against a varying parameter,
//! one series per combination of the other parameters, and the wall time per run against
//! the same parameter below (the study's density and wall-speed figures).

use super::SIZE_TWO;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::{decades, label, name};
use crate::report::series::{LeftOut, Series, describe_n, series, series_params, value_text};
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

pub fn figure(campaign: &CampaignRow, rows: &[JobRow], x: &str, y: &str) -> Figure {
    let by = series_params(campaign, &[x]);
    let metrics = vec![y.to_string(), "wall_s_total".to_string()];
    let all = series(rows, &by, x, &metrics);
    let mut seen = Seen::default();
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    for (i, s) in all.iter().enumerate() {
        let (m_y, m_t) = series_marks(s, &mut seen);
        top.push(Layer::Marks {
            name: Some(s.label.clone()),
            color: i,
            marks: m_y,
            join: true,
        });
        bottom.push(Layer::Marks {
            name: None,
            color: i,
            marks: m_t,
            join: true,
        });
    }
    let Seen {
        left,
        ns,
        off_axis,
        xs,
    } = seen;
    if ns.iter().min() == ns.iter().max() {
        // Even counts: the footer says n once, no label beside each point.
        for layer in &mut top {
            if let Layer::Marks { marks, .. } = layer {
                marks.iter_mut().for_each(|m| m.label = None);
            }
        }
    }
    let x_axis = if decades(x) && xs.iter().all(|v| *v > 0.0) {
        Axis::log(label(x))
    } else {
        Axis::auto(label(x), xs.iter().copied())
    };
    let mut footer = vec![format!(
        "campaign {}: {}; {}; error bars ±1 std",
        campaign.name,
        describe_n(ns),
        left.describe()
    )];
    if !off_axis.is_empty() {
        footer.push(format!(
            "not on the axis (not numbers): {x} = {}",
            off_axis.join(", ")
        ));
    }
    Figure {
        title: format!("{} against {}", name(y), name(x)),
        panels: panels(x_axis, y, top, bottom),
        footer,
        columns: 1,
        size: SIZE_TWO,
    }
}

/// What the series' points add up to: the runs left out, the run count and x of each
/// point with a value, and the x values that are not numbers.
#[derive(Default)]
struct Seen {
    left: LeftOut,
    ns: Vec<usize>,
    off_axis: Vec<String>,
    xs: Vec<f64>,
}

/// One series' marks: the metric (labelled with its run count) and the wall time.
fn series_marks(s: &Series, seen: &mut Seen) -> (Vec<Mark>, Vec<Mark>) {
    let mut m_y = Vec::new();
    let mut m_t = Vec::new();
    for p in &s.points {
        seen.left.add(&p.group);
        let Some(xv) = p.x.as_f64() else {
            if !seen.off_axis.contains(&value_text(&p.x)) && p.x != Value::Null {
                seen.off_axis.push(value_text(&p.x));
            }
            continue;
        };
        if let Some(st) = &p.group.stats[0] {
            seen.ns.push(st.n);
            seen.xs.push(xv);
            m_y.push(Mark {
                x: xv,
                y: st.mean,
                err: st.std,
                label: Some(format!("n={}", st.n)),
            });
        }
        if let Some(st) = &p.group.stats[1] {
            m_t.push(Mark {
                x: xv,
                y: st.mean,
                err: st.std,
                label: None,
            });
        }
    }
    (m_y, m_t)
}

/// The metric's panel above the wall time's, on the same x axis.
fn panels(x_axis: Axis, y: &str, top: Vec<Layer>, bottom: Vec<Layer>) -> Vec<Panel> {
    let costs: Vec<f64> = bottom
        .iter()
        .flat_map(|l| l.extent().into_iter().map(|e| e.1))
        .collect();
    vec![
        Panel {
            caption: None,
            x: x_axis.clone(),
            y: Axis::linear(label(y)),
            layers: top,
            legend_low: false,
            secondary: None,
        },
        Panel {
            caption: None,
            x: x_axis,
            y: Axis::auto(
                label("wall_s_total"),
                costs.into_iter().filter(|v| *v > 0.0),
            ),
            layers: bottom,
            legend_low: false,
            secondary: None,
        },
    ]
}
