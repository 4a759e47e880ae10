//! `chart size`: the AOR against `n_part` with the fit `alpha(N) = a + b exp(c N)` per
//! series (its parameters and `alpha(inf)` in the legend), and the same against `N_side`.

use super::SIZE_TWO;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::label;
use crate::report::fit::SizeFit;
use crate::report::series::{LeftOut, describe_n};
use crate::report::size_effect::{SizeRun, SizeSeries};
use crate::report::stats::summarize;

pub fn figure(campaign: &str, all: &[SizeSeries]) -> Figure {
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    let mut ns = Vec::new();
    let mut left = LeftOut::default();
    let mut footer = Vec::new();
    let mut without_angle = 0;
    for (i, s) in all.iter().enumerate() {
        left.absorb(&s.left_out);
        without_angle += s.without_angle;
        let sizes = distinct(s.runs.iter().map(|r| r.n_part));
        let mut marks_n = Vec::new();
        let mut marks_side = Vec::new();
        for &n in &sizes {
            let at: Vec<&SizeRun> = s.runs.iter().filter(|r| r.n_part == n).collect();
            let a: Vec<f64> = at.iter().map(|r| r.alpha_deg).collect();
            let st = summarize(&a).expect("one run at least");
            ns.push(st.n);
            marks_n.push(Mark {
                x: n,
                y: st.mean,
                err: st.std,
                label: None,
            });
            let sides: Vec<f64> = at.iter().filter_map(|r| r.n_side).collect();
            if let Some(side) = summarize(&sides) {
                marks_side.push(Mark {
                    x: side.mean,
                    y: st.mean,
                    err: st.std,
                    label: None,
                });
            }
        }
        let runs: Vec<(f64, f64)> = s.runs.iter().map(|r| (r.n_part, r.alpha_deg)).collect();
        let runs_side: Vec<(f64, f64)> = s
            .runs
            .iter()
            .filter_map(|r| Some((r.n_side?, r.alpha_deg)))
            .collect();
        top.push(Layer::Scatter {
            name: None,
            color: i,
            points: runs,
        });
        bottom.push(Layer::Scatter {
            name: None,
            color: i,
            points: runs_side,
        });
        top.push(Layer::Marks {
            name: Some(s.label.clone()),
            color: i,
            marks: marks_n,
            join: false,
        });
        bottom.push(Layer::Marks {
            name: Some(s.label.clone()),
            color: i,
            marks: marks_side,
            join: false,
        });
        match &s.fit {
            Ok(fit) => {
                let (lo, hi) = (sizes[0], sizes[sizes.len() - 1]);
                let curve: Vec<(f64, f64)> = (0..=60)
                    .map(|k| lo + (hi - lo) * f64::from(k) / 60.0)
                    .map(|n| (n, fit.eval(n)))
                    .collect();
                top.push(Layer::Curve {
                    name: Some(fit_text(fit)),
                    color: i,
                    points: curve.clone(),
                    dashed: false,
                });
                // N_side grows as N^(1/3) (lengths scaled by (N/N_ref)^(1/3)): map the
                // curve with the series' mean N_side / N^(1/3).
                let ks: Vec<f64> = s
                    .runs
                    .iter()
                    .filter_map(|r| Some(r.n_side? / r.n_part.cbrt()))
                    .collect();
                if let Some(k) = summarize(&ks) {
                    let mapped = curve.iter().map(|&(n, a)| (k.mean * n.cbrt(), a)).collect();
                    bottom.push(Layer::Curve {
                        name: None,
                        color: i,
                        points: mapped,
                        dashed: false,
                    });
                }
            }
            Err(e) => footer.push(format!("{}: no fit: {e}", s.label)),
        }
    }
    footer.insert(
        0,
        format!(
            "campaign {campaign}: {}; error bars ±1 std, small circles single runs; {}{}",
            describe_n(ns),
            left.describe(),
            if without_angle > 0 {
                format!(", {without_angle} settled without an angle")
            } else {
                String::new()
            }
        ),
    );
    Figure {
        title: "size effect: α(N) = a + b exp(c N)".into(),
        panels: vec![
            Panel {
                caption: None,
                x: Axis::linear(label("n_part")),
                y: Axis::linear(label("aor_deg")),
                layers: top,
                legend_low: false,
            },
            Panel {
                caption: None,
                x: Axis::linear(
                    "particles along one side of the base N_side = (N/V_box)^(1/3) L_η (–)",
                ),
                y: Axis::linear(label("aor_deg")),
                layers: bottom,
                legend_low: false,
            },
        ],
        footer,
        size: SIZE_TWO,
    }
}

/// The fit's parameters with their standard errors, and `alpha(inf)`.
pub fn fit_text(f: &SizeFit) -> String {
    let inf = f
        .alpha_inf()
        .map_or("α(∞) undefined (c ≥ 0)".into(), |(a, e)| {
            format!("α(∞) = {a:.2} ± {e:.2}°")
        });
    format!(
        "a = {:.2} ± {:.2}, b = {:.3} ± {:.3}, c = {:.3e} ± {:.1e}; {inf}",
        f.a, f.se_a, f.b, f.se_b, f.c, f.se_c
    )
}

fn distinct(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = v.collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}
