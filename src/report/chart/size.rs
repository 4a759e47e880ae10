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
        let (marks_n, marks_side) = size_marks(&s.runs, &sizes, &mut ns);
        top.push(Layer::Scatter {
            name: None,
            color: i,
            points: s.runs.iter().map(|r| (r.n_part, r.alpha_deg)).collect(),
        });
        bottom.push(Layer::Scatter {
            name: None,
            color: i,
            points: s
                .runs
                .iter()
                .filter_map(|r| Some((r.n_side?, r.alpha_deg)))
                .collect(),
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
                let (on_n, on_side) = fit_curves(fit, &s.runs, &sizes, i);
                top.push(on_n);
                bottom.extend(on_side);
            }
            Err(e) => footer.push(format!("{}: no fit: {e}", s.label)),
        }
    }
    let no_side = all
        .iter()
        .flat_map(|s| &s.runs)
        .filter(|r| r.n_side.is_none())
        .count();
    if no_side > 0 {
        footer.push(format!(
            "{no_side} runs without N_side (no initial void ratio, or not the clump model) are not in the lower panel"
        ));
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
        panels: panels(top, bottom),
        footer,
        columns: 1,
        size: SIZE_TWO,
    }
}

/// Mean ± std of the angle per size, against `n_part` and against the size's mean
/// `N_side` (where its runs have one); each size's run count goes to `ns`.
fn size_marks(runs: &[SizeRun], sizes: &[f64], ns: &mut Vec<usize>) -> (Vec<Mark>, Vec<Mark>) {
    let mut marks_n = Vec::new();
    let mut marks_side = Vec::new();
    for &n in sizes {
        let at: Vec<&SizeRun> = runs.iter().filter(|r| r.n_part == n).collect();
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
    (marks_n, marks_side)
}

/// The fitted curve over the series' sizes, named by its parameters, and the same
/// against `N_side` where every size has one: mapped through the sizes' mean `N_side`
/// (piecewise linear, so the curve meets the points whatever e_0 does with the size).
fn fit_curves(
    fit: &SizeFit,
    runs: &[SizeRun],
    sizes: &[f64],
    color: usize,
) -> (Layer, Option<Layer>) {
    let (lo, hi) = (sizes[0], sizes[sizes.len() - 1]);
    let curve: Vec<(f64, f64)> = (0..=60)
        .map(|k| lo + (hi - lo) * f64::from(k) / 60.0)
        .map(|n| (n, fit.eval(n)))
        .collect();
    let knots: Vec<(f64, f64)> = marks_side_knots(runs, sizes);
    let on_side = (knots.len() == sizes.len()).then(|| Layer::Curve {
        name: None,
        color,
        points: curve.iter().map(|&(n, a)| (interp(&knots, n), a)).collect(),
        dashed: false,
    });
    let on_n = Layer::Curve {
        name: Some(fit_text(fit)),
        color,
        points: curve,
        dashed: false,
    };
    (on_n, on_side)
}

/// The panel against `n_part` above the one against `N_side`.
fn panels(top: Vec<Layer>, bottom: Vec<Layer>) -> Vec<Panel> {
    vec![
        Panel {
            caption: None,
            x: Axis::linear(label("n_part")),
            y: Axis::linear(label("aor_deg")),
            layers: top,
            legend_low: false,
            secondary: None,
        },
        Panel {
            caption: None,
            x: Axis::linear(
                "particles along one side of the base N_side = (N/V_box)^(1/3) L_η (–)",
            ),
            y: Axis::linear(label("aor_deg")),
            layers: bottom,
            legend_low: false,
            secondary: None,
        },
    ]
}

/// The fit's parameters with their standard errors, and `alpha(inf)`.
pub fn fit_text(f: &SizeFit) -> String {
    let inf = f
        .alpha_inf()
        .map_or("α(∞) undefined (c ≥ 0)".into(), |(a, e)| {
            format!("α(∞) = {a:.2} ± {e:.2}°")
        });
    let loose = if f.se_b > f.b.abs() || f.se_c > f.c.abs() {
        " (b, c not determined)"
    } else {
        ""
    };
    format!(
        "a = {:.2} ± {:.2}, b = {} ± {}, c = {} ± {}{loose}; {inf}",
        f.a,
        f.se_a,
        num(f.b),
        num(f.se_b),
        num(f.c),
        num(f.se_c)
    )
}

/// Three significant figures, in scientific notation when large or small.
fn num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

/// `(N, mean N_side)` per size, where every run of the size has an `N_side`.
fn marks_side_knots(runs: &[SizeRun], sizes: &[f64]) -> Vec<(f64, f64)> {
    sizes
        .iter()
        .filter_map(|&n| {
            let v: Vec<f64> = runs
                .iter()
                .filter(|r| r.n_part == n)
                .filter_map(|r| r.n_side)
                .collect();
            summarize(&v).map(|s| (n, s.mean))
        })
        .collect()
}

/// Piecewise-linear interpolation through sorted knots (held at the ends).
fn interp(knots: &[(f64, f64)], x: f64) -> f64 {
    match knots.iter().position(|k| k.0 >= x) {
        Some(0) => knots[0].1,
        None => knots[knots.len() - 1].1,
        Some(i) => {
            let ((x0, y0), (x1, y1)) = (knots[i - 1], knots[i]);
            y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        }
    }
}

fn distinct(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = v.collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_meets_the_knots_and_holds_at_the_ends() {
        let k = [(100.0, 4.0), (200.0, 5.0), (400.0, 6.0)];
        assert_eq!(interp(&k, 100.0), 4.0);
        assert_eq!(interp(&k, 150.0), 4.5);
        assert_eq!(interp(&k, 300.0), 5.5);
        assert_eq!(interp(&k, 50.0), 4.0);
        assert_eq!(interp(&k, 500.0), 6.0);
    }
}
