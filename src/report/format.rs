//! Rendering reports: an aligned text table, Markdown, CSV (one row per group and metric)
//! or JSON.

use super::Report;
use super::stats::Summary;
use serde_json::Value;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Markdown,
    Csv,
    Json,
}

pub fn render(reports: &[Report], format: Format) -> String {
    match format {
        Format::Json => serde_json::to_string_pretty(reports).expect("plain data") + "\n",
        Format::Csv => csv(reports),
        Format::Table | Format::Markdown => reports
            .iter()
            .map(|r| text(r, format == Format::Markdown))
            .collect::<Vec<_>>()
            .join("\n"),
    }
}

const COUNTS: [&str; 5] = ["settled", "not_settled", "unstable", "failed", "unfinished"];
const STATS: [&str; 5] = ["n", "mean", "std", "min", "max"];

fn text(r: &Report, markdown: bool) -> String {
    let mut header: Vec<String> = r.by.clone();
    header.extend(COUNTS.iter().map(|s| s.to_string()));
    let counts: Vec<Vec<String>> = r
        .groups
        .iter()
        .map(|g| {
            let mut row: Vec<String> = g.values.iter().map(plain).collect();
            row.extend(
                [g.settled, g.not_settled, g.unstable, g.failed, g.unfinished]
                    .iter()
                    .map(usize::to_string),
            );
            row
        })
        .collect();
    let mut stats_header: Vec<String> = r.by.clone();
    stats_header.push("metric".into());
    stats_header.extend(STATS.iter().map(|s| s.to_string()));
    let mut stats = Vec::new();
    for g in &r.groups {
        for (metric, s) in r.metrics.iter().zip(&g.stats) {
            let mut row: Vec<String> = g.values.iter().map(plain).collect();
            row.push(metric.clone());
            row.extend(summary_cells(s.as_ref(), short));
            stats.push(row);
        }
    }
    let title = if markdown {
        format!("## {}\n\n", r.campaign)
    } else {
        format!(
            "campaign {} (grouped by {})\n\n",
            r.campaign,
            r.by.join(", ")
        )
    };
    format!(
        "{title}{}\n{}",
        grid(&header, &counts, markdown),
        grid(&stats_header, &stats, markdown)
    )
}

fn summary_cells(s: Option<&Summary>, number: fn(f64) -> String) -> Vec<String> {
    match s {
        None => vec!["0".into(), "-".into(), "-".into(), "-".into(), "-".into()],
        Some(s) => vec![
            s.n.to_string(),
            number(s.mean),
            s.std.map_or("-".into(), number),
            number(s.min),
            number(s.max),
        ],
    }
}

pub(super) fn grid(header: &[String], rows: &[Vec<String>], markdown: bool) -> String {
    let widths: Vec<usize> = (0..header.len())
        .map(|i| {
            rows.iter()
                .map(|r| r[i].len())
                .chain([header[i].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:>w$}"))
            .collect();
        if markdown {
            format!("| {} |", padded.join(" | "))
        } else {
            padded.join("  ").trim_end().to_string()
        }
    };
    let mut out = vec![line(header)];
    if markdown {
        let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
        out.push(format!("|-{}-|", rule.join("-|-")));
    }
    out.extend(rows.iter().map(|r| line(r)));
    out.join("\n") + "\n"
}

fn csv(reports: &[Report]) -> String {
    let mut params: Vec<String> = Vec::new();
    for p in reports.iter().flat_map(|r| &r.by) {
        if !params.contains(p) {
            params.push(p.clone());
        }
    }
    let mut header = vec!["campaign".to_string()];
    header.extend(params.iter().cloned());
    header.push("metric".into());
    header.extend(STATS.iter().map(|s| s.to_string()));
    header.extend(COUNTS.iter().map(|s| s.to_string()));
    let mut out = vec![header.join(",")];
    for r in reports {
        for g in &r.groups {
            for (metric, s) in r.metrics.iter().zip(&g.stats) {
                let mut row = vec![csv_cell(&r.campaign)];
                for p in &params {
                    let v =
                        r.by.iter()
                            .position(|b| b == p)
                            .map(|i| plain(&g.values[i]));
                    row.push(csv_cell(&v.unwrap_or_default()));
                }
                row.push(csv_cell(metric));
                row.extend(
                    summary_cells(s.as_ref(), |v| v.to_string())
                        .into_iter()
                        .map(|c| if c == "-" { String::new() } else { c }),
                );
                row.extend(
                    [g.settled, g.not_settled, g.unstable, g.failed, g.unfinished]
                        .iter()
                        .map(usize::to_string),
                );
                out.push(row.join(","));
            }
        }
    }
    out.join("\n") + "\n"
}

/// A CSV field, quoted when it must be.
pub fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A JSON value as a cell: strings without their quotes.
pub fn plain(v: &Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}

/// Four significant figures, in scientific notation when large or small.
pub(super) fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}
