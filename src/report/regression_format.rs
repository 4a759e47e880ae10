//! Rendering `report --regress`: the coefficients with their 95 % intervals, then one row
//! per group and response with the fit's quality and its leave-one-grain-out error (text
//! or Markdown), or JSON.

use super::format::{Format, grid, short};
use super::shape_regression::ShapeRegression;
use serde_json::json;

pub fn render(campaign: &str, by: &[String], list: &[ShapeRegression], format: Format) -> String {
    if format == Format::Json || format == Format::Csv {
        return serde_json::to_string_pretty(&json!({
            "campaign": campaign, "by": by, "regressions": list
        }))
        .expect("plain data")
            + "\n";
    }
    let md = format == Format::Markdown;
    let cells = |v: &[&str]| -> Vec<String> { v.iter().map(|s| s.to_string()).collect() };
    let mut coefficients = Vec::new();
    for s in list {
        for c in s.fit.iter().flat_map(|f| &f.coefficients) {
            coefficients.push(vec![
                s.group.clone(),
                s.response.clone(),
                c.name.clone(),
                short(c.estimate),
                short(c.se),
                short(c.lo),
                short(c.hi),
            ]);
        }
    }
    let quality: Vec<Vec<String>> = list.iter().map(quality_row).collect();
    let mut notes: Vec<String> = list.iter().flat_map(|s| s.notes.clone()).collect();
    for s in list {
        if s.left_out.total() + s.without_values > 0 {
            notes.push(format!(
                "{}, {}: {}, {} settled without the values",
                s.group,
                s.response,
                s.left_out.describe(),
                s.without_values
            ));
        }
        if let Some(l) = &s.logo {
            let each: Vec<String> = l
                .groups
                .iter()
                .map(|g| format!("{} {}", g.group, g.error.map_or("-".into(), short)))
                .collect();
            notes.push(format!(
                "{}, {}: leave-one-grain-out error (predicted - observed mean): {}",
                s.group,
                s.response,
                each.join(", ")
            ));
        }
    }
    format!(
        "campaign {campaign}: least squares of each response on the grain's shape, per {} (settled runs; 95 % intervals by Student's t on n - p - 1 dof; logo_rms: RMS over grains of the fit without the grain at its mean)\n\n{}\n{}{}",
        if by.is_empty() {
            "campaign".to_string()
        } else {
            by.join(", ")
        },
        grid(
            &cells(&[
                "group",
                "response",
                "coefficient",
                "estimate",
                "se",
                "ci95_lo",
                "ci95_hi"
            ]),
            &coefficients,
            md
        ),
        grid(
            &cells(&[
                "group",
                "response",
                "runs",
                "grains",
                "r2",
                "adj_r2",
                "resid_std",
                "logo_rms",
                "predictors",
            ]),
            &quality,
            md
        ),
        notes.iter().map(|n| format!("{n}\n")).collect::<String>()
    )
}

fn quality_row(s: &ShapeRegression) -> Vec<String> {
    let f = s.fit.as_ref();
    let cell = |v: Option<f64>| v.map_or("-".to_string(), short);
    vec![
        s.group.clone(),
        s.response.clone(),
        s.runs.to_string(),
        s.grains.to_string(),
        cell(f.map(|f| f.r2)),
        cell(f.map(|f| f.adj_r2)),
        cell(f.map(|f| f.residual_std)),
        cell(s.logo.as_ref().and_then(|l| l.rms)),
        s.predictors.join(","),
    ]
}
