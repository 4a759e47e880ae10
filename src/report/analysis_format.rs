//! Rendering `report --fits`, `report --compare` and `report --equivalence`: aligned tables
//! (or Markdown) with the runs counted and left out, or JSON.

use super::compare::{Comparison, Selector};
use super::equivalence::{DeviceEquivalence, EquivalenceSpec, Level, MetricTest};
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

pub fn equivalence(spec: &EquivalenceSpec, list: &[DeviceEquivalence], format: Format) -> String {
    if format == Format::Json || format == Format::Csv {
        return serde_json::to_string_pretty(&json!({ "spec": spec, "devices": list }))
            .expect("plain data")
            + "\n";
    }
    let header: Vec<String> = [
        "device", &spec.x, "metric", "n", "n_ref", "mean", "mean_ref", "diff", "ci_lo", "ci_hi",
        "margin", "p", "verdict",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for d in list {
        if d.reference_left_out.total() > 0 {
            notes.push(format!(
                "{} reference {} = {}: {}",
                d.device,
                spec.x,
                d.reference,
                d.reference_left_out.describe()
            ));
        }
        for s in &d.steps {
            rows.extend(s.tests.iter().map(|t| test_row(&d.device, &s.x, t)));
            if s.left_out.total() > 0 {
                notes.push(format!(
                    "{} {} = {}: {} (a step with runs left out is not free)",
                    d.device,
                    spec.x,
                    s.x,
                    s.left_out.describe()
                ));
            }
        }
        notes.push(format!(
            "{}: largest free {}: {}",
            d.device,
            spec.x,
            d.largest_free
                .as_ref()
                .map_or("none".to_string(), |x| format!(
                    "{x} (every metric equivalent at it and at every smaller step)"
                ))
        ));
    }
    let level = 100.0 * (1.0 - 2.0 * spec.alpha);
    format!(
        "campaign {}: each {} against {} = {}; diff = mean - mean_ref with its {level:.0} % interval (Welch); equivalent when the interval lies inside +-margin (two one-sided tests at {})\n\n{}{}",
        spec.campaign,
        spec.x,
        spec.x,
        spec.reference,
        spec.alpha,
        grid(&header, &rows, format == Format::Markdown),
        notes.iter().map(|n| format!("{n}\n")).collect::<String>()
    )
}

/// One metric's test at one step: the counts, means, difference with its interval, the
/// margin, p and the verdict.
fn test_row(device: &str, x: &Level, t: &MetricTest) -> Vec<String> {
    let cell = |v: Option<f64>| v.map_or("-".to_string(), short);
    let verdict = match t.tost {
        Some(x) if x.equivalent => "equivalent",
        Some(_) => "not shown",
        None => "too few runs",
    };
    vec![
        device.to_string(),
        x.to_string(),
        t.metric.clone(),
        t.step.map_or(0, |v| v.n).to_string(),
        t.reference.map_or(0, |v| v.n).to_string(),
        cell(t.step.map(|v| v.mean)),
        cell(t.reference.map(|v| v.mean)),
        cell(t.tost.map(|x| x.diff)),
        cell(t.tost.map(|x| x.lo)),
        cell(t.tost.map(|x| x.hi)),
        t.tost.map_or("-".into(), |x| short(x.margin)),
        cell(t.tost.map(|x| x.p)),
        verdict.to_string(),
    ]
}
