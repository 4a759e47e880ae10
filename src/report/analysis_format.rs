//! Rendering `report --fits` and `report --compare`: aligned tables (or Markdown) with the
//! runs counted and left out, or JSON.

use super::compare::{Comparison, Selector};
use super::format::{Format, grid, short};
use super::size_effect::SizeSeries;
use serde_json::json;

pub fn fits(campaign: &str, series: &[SizeSeries], format: Format) -> String {
    if format == Format::Json || format == Format::Csv {
        return serde_json::to_string_pretty(&json!({ "campaign": campaign, "fits": series }))
            .expect("plain data")
            + "\n";
    }
    let header: Vec<String> = [
        "series",
        "runs",
        "sizes",
        "left_out",
        "a",
        "se_a",
        "b",
        "se_b",
        "c",
        "se_c",
        "alpha_inf",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut notes = Vec::new();
    let rows: Vec<Vec<String>> = series
        .iter()
        .map(|s| {
            let mut sizes: Vec<f64> = s.runs.iter().map(|r| r.n_part).collect();
            sizes.sort_by(f64::total_cmp);
            sizes.dedup();
            let mut row = vec![
                s.label.clone(),
                s.runs.len().to_string(),
                sizes.len().to_string(),
                (s.left_out.total() + s.without_angle).to_string(),
            ];
            match &s.fit {
                Ok(f) => {
                    if f.se_b > f.b.abs() || f.se_c > f.c.abs() {
                        notes.push(format!(
                            "{}: b and c are not determined by the data (standard error above the value): no size effect resolved",
                            s.label
                        ));
                    }
                    row.extend([f.a, f.se_a, f.b, f.se_b, f.c, f.se_c].map(short));
                    row.push(
                        f.alpha_inf()
                            .map_or("-".into(), |(a, e)| format!("{} ± {}", short(a), short(e))),
                    );
                }
                Err(e) => {
                    row.extend(std::iter::repeat_n("-".to_string(), 7));
                    notes.push(format!("{}: {e}", s.label));
                }
            }
            if s.left_out.total() + s.without_angle > 0 {
                notes.push(format!(
                    "{}: {}, {} settled without an angle",
                    s.label,
                    s.left_out.describe(),
                    s.without_angle
                ));
            }
            row
        })
        .collect();
    let md = format == Format::Markdown;
    format!(
        "size effect alpha(N) = a + b exp(c N), campaign {campaign} (alpha in degrees, c per grain)\n\n{}{}",
        grid(&header, &rows, md),
        notes.iter().map(|n| format!("{n}\n")).collect::<String>()
    )
}

pub fn compare(a: &Selector, b: &Selector, list: &[Comparison], format: Format) -> String {
    if format == Format::Json || format == Format::Csv {
        return serde_json::to_string_pretty(&json!({
            "a": a.to_string(), "b": b.to_string(), "comparisons": list
        }))
        .expect("plain data")
            + "\n";
    }
    let header: Vec<String> = [
        "device",
        "metric",
        "n_a",
        "mean_a",
        "std_a",
        "left_out_a",
        "n_b",
        "mean_b",
        "std_b",
        "left_out_b",
        "diff",
        "se",
        "t",
        "dof",
        "p",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cell = |v: Option<f64>| v.map_or("-".to_string(), short);
    let rows: Vec<Vec<String>> = list
        .iter()
        .map(|c| {
            let w = c.welch;
            vec![
                c.device.clone(),
                c.metric.clone(),
                c.a.stats.map_or(0, |s| s.n).to_string(),
                cell(c.a.stats.map(|s| s.mean)),
                cell(c.a.stats.and_then(|s| s.std)),
                c.a.left_out.total().to_string(),
                c.b.stats.map_or(0, |s| s.n).to_string(),
                cell(c.b.stats.map(|s| s.mean)),
                cell(c.b.stats.and_then(|s| s.std)),
                c.b.left_out.total().to_string(),
                cell(w.map(|w| w.diff)),
                cell(w.map(|w| w.se)),
                cell(w.map(|w| w.t)),
                cell(w.map(|w| w.dof)),
                cell(w.map(|w| w.p)),
            ]
        })
        .collect();
    format!(
        "A = {a}, B = {b}: diff = mean_A - mean_B, se = sqrt(s_A^2/n_A + s_B^2/n_B), Welch t-test (two-sided p); left out = not settled, unstable, failed, unfinished\n\n{}",
        grid(&header, &rows, format == Format::Markdown)
    )
}
