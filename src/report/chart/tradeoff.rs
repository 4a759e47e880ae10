//! `chart tradeoff`: speed against accuracy. For each value of a speed-up parameter, the
//! mean wall time per run (log axis) against the AOR (mean ± std) or its deviation from
//! the most faithful setting, each point labelled with its value; a dashed band for the
//! faithful setting's repeatability (± one std), so one sees which speed-ups are free.

use super::SIZE;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::{label, name};
use crate::report::format::plain;
use crate::report::series::value_text;
use crate::report::series::{LeftOut, Series, describe_n, series, series_params};
use crate::store::{CampaignRow, JobRow};
use serde_json::Value;

/// `faithful`: the parameter value taken as the reference; `None`: the most expensive
/// (largest mean wall time) of each series. `deviation`: plot `alpha - alpha_faithful`.
/// `time`: the wall-time column (`wall_s_total`, or `wall_s_collapse` where some runs
/// generated their samples and others read them from the cache).
pub fn figure(
    campaign: &CampaignRow,
    rows: &[JobRow],
    x: &str,
    faithful: Option<&str>,
    deviation: bool,
    time: &str,
) -> Figure {
    let by = series_params(campaign, &[x]);
    let metrics = vec!["aor_deg".to_string(), time.to_string()];
    let mut layers = Vec::new();
    let mut bands = Vec::new();
    let mut left = LeftOut::default();
    let mut ns = Vec::new();
    let mut refs = Vec::new();
    for (i, s) in series(rows, &by, x, &metrics).iter().enumerate() {
        let Some(f) = against_faithful(s, faithful, deviation, &mut left, &mut ns) else {
            continue;
        };
        refs.push((s.label.clone(), f.value));
        layers.push(Layer::Marks {
            name: Some(s.label.clone()),
            color: i,
            marks: f.marks,
            join: false,
        });
        bands.push(Layer::Band {
            name: bands
                .is_empty()
                .then(|| "faithful setting ± 1 std".to_string()),
            color: i,
            lo: f.lo,
            hi: f.hi,
        });
    }
    bands.extend(layers);
    let y = if deviation {
        "AOR deviation from the faithful setting α − α_ref (°)".to_string()
    } else {
        label("aor_deg")
    };
    Figure {
        title: format!("speed against accuracy: {}", name(x)),
        panels: vec![Panel {
            caption: None,
            x: Axis::log(label(time)),
            y: Axis::linear(y),
            layers: bands,
            legend_low: false,
            secondary: None,
        }],
        footer: vec![
            format!(
                "campaign {}: points labelled with {x}; {}; error bars ±1 std; {}",
                campaign.name,
                describe_n(ns),
                left.describe()
            ),
            faithful_line(x, &refs, faithful.is_some()),
        ],
        columns: 1,
        size: SIZE,
    }
}

/// One series against its faithful setting: the marks (wall time, angle or its
/// deviation, labelled with the value), the faithful value and its band of ± one std.
struct Faithful {
    marks: Vec<Mark>,
    value: String,
    lo: f64,
    hi: f64,
}

/// `None` when the series has no point at the faithful setting; every point's runs
/// left out count in `left`, and each plotted point's run count goes to `ns`.
fn against_faithful(
    s: &Series,
    faithful: Option<&str>,
    deviation: bool,
    left: &mut LeftOut,
    ns: &mut Vec<usize>,
) -> Option<Faithful> {
    // (value, aor summary, mean wall time)
    let pts: Vec<(&Value, _, f64)> = s
        .points
        .iter()
        .inspect(|p| left.add(&p.group))
        .filter_map(|p| Some((&p.x, p.group.stats[0]?, p.group.stats[1]?.mean)))
        .collect();
    let reference = match faithful {
        Some(f) => pts.iter().find(|p| same(p.0, f)),
        None => pts.iter().max_by(|a, b| a.2.total_cmp(&b.2)),
    };
    let &(ref_x, ref_s, _) = reference?;
    let shift = if deviation { ref_s.mean } else { 0.0 };
    let spread = ref_s.std.unwrap_or(0.0);
    let marks = pts
        .iter()
        .map(|(v, st, t)| {
            ns.push(st.n);
            Mark {
                x: *t,
                y: st.mean - shift,
                err: st.std,
                label: Some(value_text(v)),
            }
        })
        .collect();
    Some(Faithful {
        marks,
        value: value_text(ref_x),
        lo: ref_s.mean - shift - spread,
        hi: ref_s.mean - shift + spread,
    })
}

/// A parameter value against its text: equal as text or as numbers.
fn same(v: &Value, text: &str) -> bool {
    plain(v) == text || matches!((v.as_f64(), text.parse::<f64>()), (Some(a), Ok(b)) if a == b)
}

/// "faithful setting: x = v (the most expensive)", or one value per series when they differ.
fn faithful_line(x: &str, refs: &[(String, String)], given: bool) -> String {
    let why = if given {
        "as asked"
    } else {
        "the most expensive of each series"
    };
    match refs.first() {
        Some((_, v)) if refs.iter().all(|r| r.1 == *v) => {
            format!("faithful (reference) setting: {x} = {v} ({why})")
        }
        _ => format!(
            "faithful (reference) setting ({why}): {}",
            refs.iter()
                .map(|(l, v)| format!("{l}: {v}"))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    }
}
