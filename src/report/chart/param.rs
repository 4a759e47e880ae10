//! `chart param`: a metric (mean ± one standard deviation) against a varying parameter,
//! one series per combination of the other parameters, and the wall time per run against
//! the same parameter below (the study's density and wall-speed figures).

use super::SIZE_TWO;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::{decades, label, name};
use crate::report::series::{LeftOut, describe_n, series, series_params, value_text};
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

pub fn figure(campaign: &CampaignRow, rows: &[JobRow], x: &str, y: &str) -> Figure {
    let by = series_params(campaign, &[x]);
    let metrics = vec![y.to_string(), "wall_s_total".to_string()];
    let all = series(rows, &by, x, &metrics);
    let mut left = LeftOut::default();
    let mut ns = Vec::new();
    let mut off_axis: Vec<String> = Vec::new();
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    let mut xs = Vec::new();
    for (i, s) in all.iter().enumerate() {
        let mut m_y = Vec::new();
        let mut m_t = Vec::new();
        for p in &s.points {
            left.add(&p.group);
            let Some(xv) = p.x.as_f64() else {
                if !off_axis.contains(&value_text(&p.x)) && p.x != Value::Null {
                    off_axis.push(value_text(&p.x));
                }
                continue;
            };
            if let Some(st) = &p.group.stats[0] {
                ns.push(st.n);
                xs.push(xv);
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
    let costs: Vec<f64> = bottom
        .iter()
        .flat_map(|l| l.extent().into_iter().map(|e| e.1))
        .collect();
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
        panels: vec![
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
        ],
        footer,
        columns: 1,
        size: SIZE_TWO,
    }
}
