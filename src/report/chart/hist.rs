//! `chart hist`: the distribution of a metric per group of settled runs (the
//! repeatability figure), on shared bins.

use super::SIZE;
use super::figure::{Axis, Figure, Layer, Panel};
use super::labels::{label, name};
use crate::report::series::{LeftOut, left_out, metric, split_rows};
use crate::report::stats::summarize;
use crate::store::JobRow;

/// `bins`: `None` for Sturges' rule on the largest group.
pub fn figure(
    campaign: &str,
    rows: &[JobRow],
    by: &[String],
    y: &str,
    bins: Option<usize>,
) -> Figure {
    let groups = settled_values(rows, by, y);
    let all: Vec<f64> = groups.iter().flat_map(|g| g.1.iter().copied()).collect();
    let largest = groups.iter().map(|g| g.1.len()).max().unwrap_or(0);
    let k = bins
        .unwrap_or_else(|| ((largest.max(1) as f64).log2().ceil() as usize + 1).max(5))
        .max(1);
    let (lo, hi) = match summarize(&all) {
        Some(s) if s.max > s.min => (s.min, s.max),
        Some(s) => (s.min - 0.5, s.max + 0.5),
        None => (0.0, 1.0),
    };
    let w = (hi - lo) / k as f64;
    let mut layers = Vec::new();
    let mut left = LeftOut::default();
    let mut ns = Vec::new();
    for (i, (name, v, l)) in groups.iter().enumerate() {
        left.absorb(l);
        let bars = bin(v, lo, w, k);
        ns.push(v.len());
        let text = legend(name, v);
        layers.push(Layer::Bars {
            name: Some(text),
            color: i,
            bars,
        });
    }
    let total: usize = ns.iter().sum();
    Figure {
        title: format!("distribution of {}", name(y)),
        panels: vec![Panel {
            caption: None,
            x: Axis::linear(label(y)),
            y: Axis::linear("runs per bin (–)"),
            layers,
            legend_low: false,
            secondary: None,
        }],
        footer: vec![format!(
            "campaign {campaign}: {total} settled runs in {} group{}, {k} bins of {w:.3}; legend: n, mean ± std; {}",
            groups.len(),
            if groups.len() == 1 { "" } else { "s" },
            left.describe()
        )],
        columns: 1,
        size: SIZE,
    }
}

/// Per group of `by`: its label, the settled runs' values of `y`, the runs left out.
fn settled_values(rows: &[JobRow], by: &[String], y: &str) -> Vec<(String, Vec<f64>, LeftOut)> {
    split_rows(rows, by)
        .into_iter()
        .map(|(l, g)| {
            let v = g
                .iter()
                .filter(|r| r.settled())
                .filter_map(|r| metric(r, y))
                .collect();
            (l, v, left_out(&g))
        })
        .collect()
}

/// The non-empty bins of `k` from `lo`, `w` wide, as (from, to, count); the last bin
/// holds the maximum.
fn bin(v: &[f64], lo: f64, w: f64, k: usize) -> Vec<(f64, f64, f64)> {
    let mut counts = vec![0usize; k];
    for x in v {
        let b = (((x - lo) / w).floor() as usize).min(k - 1);
        counts[b] += 1;
    }
    counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(b, c)| (lo + w * b as f64, lo + w * (b + 1) as f64, *c as f64))
        .collect()
}

/// The group's legend entry: n, mean ± std.
fn legend(name: &str, v: &[f64]) -> String {
    match summarize(v) {
        Some(s) => format!(
            "{name} (n={}, {:.3} ± {:.3})",
            s.n,
            s.mean,
            s.std.unwrap_or(0.0)
        ),
        None => format!("{name} (n=0)"),
    }
}
