//! `chart states`: the final heaps in the `(e, p)` plane, with a critical-state line
//! `e = E_REF - LAMBDA (p / 100 kPa)^XI` when given, and `alpha` against `phi_mob`.

use super::SIZE_TWO;
use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::label;
use crate::report::series::{LeftOut, left_out, metric, split_rows};
use crate::store::{CampaignRow, JobRow};

/// Critical-state line parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Csl {
    pub e_ref: f64,
    pub lambda: f64,
    pub xi: f64,
}

impl Csl {
    pub fn void_ratio(&self, p_pa: f64) -> f64 {
        self.e_ref - self.lambda * (p_pa / 1e5).powf(self.xi)
    }
}

/// One series per value of the `by` parameters (e.g. `device`).
pub fn figure(campaign: &CampaignRow, rows: &[JobRow], by: &[String], csl: Option<Csl>) -> Figure {
    let (mut ep, mut aphi) = (Vec::new(), Vec::new());
    let mut left = LeftOut::default();
    let (mut plotted, mut missing) = (0, 0);
    let mut all_p = Vec::new();
    for (i, (name, group)) in split_rows(rows, by).into_iter().enumerate() {
        let l = left_out(&group);
        left.absorb(&l);
        let runs: Vec<&&JobRow> = group.iter().filter(|r| r.settled()).collect();
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter_map(|r| Some((metric(r, "mean_stress_pa")?, metric(r, "void_ratio_final")?)))
            .collect();
        let angles: Vec<(f64, f64)> = runs
            .iter()
            .filter_map(|r| Some((metric(r, "phi_mob_deg")?, metric(r, "aor_deg")?)))
            .collect();
        plotted += pts.len();
        missing += runs.len() - pts.len();
        all_p.extend(pts.iter().map(|p| p.0));
        let marks = |v: &[(f64, f64)]| -> Vec<Mark> {
            v.iter()
                .map(|&(x, y)| Mark {
                    x,
                    y,
                    err: None,
                    label: None,
                })
                .collect()
        };
        ep.push(Layer::Marks {
            name: Some(format!("{name} (n={})", pts.len())),
            color: i,
            marks: marks(&pts),
            join: false,
        });
        aphi.push(Layer::Marks {
            name: Some(format!("{name} (n={})", angles.len())),
            color: i,
            marks: marks(&angles),
            join: false,
        });
    }
    let log_p = crate::report::chart::figure::spans_decades(all_p.iter().copied());
    if let Some(c) = csl {
        ep.extend(csl_curve(c, &all_p));
    }
    let p_axis = if log_p {
        Axis::log(label("mean_stress_pa"))
    } else {
        Axis::linear(label("mean_stress_pa"))
    };
    let mut footer = vec![format!(
        "campaign {}: each point one settled run, {plotted} runs; {}",
        campaign.name,
        left.describe()
    )];
    if missing > 0 {
        footer.push(format!(
            "{missing} settled runs without a final void ratio or mean stress"
        ));
    }
    Figure {
        title: "heap states: (e, p) and α against φ_mob".into(),
        panels: panels(p_axis, ep, aphi),
        footer,
        columns: 1,
        size: SIZE_TWO,
    }
}

/// The critical-state line over the runs' range of mean stress, log-spaced.
fn csl_curve(c: Csl, all_p: &[f64]) -> Option<Layer> {
    let (lo, hi) = all_p
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &p| (a.min(p), b.max(p)));
    if !(lo.is_finite() && hi > 0.0) {
        return None;
    }
    let curve = (0..=60)
        .map(|k| lo * (hi / lo).powf(f64::from(k) / 60.0))
        .map(|p| (p, c.void_ratio(p)))
        .collect();
    Some(Layer::Curve {
        name: Some(format!(
            "CSL e = {} − {} (p/100 kPa)^{}",
            c.e_ref, c.lambda, c.xi
        )),
        color: 6,
        points: curve,
        dashed: true,
    })
}

/// The `(e, p)` panel above the angle against `phi_mob`.
fn panels(p_axis: Axis, ep: Vec<Layer>, aphi: Vec<Layer>) -> Vec<Panel> {
    vec![
        Panel {
            caption: None,
            x: p_axis,
            y: Axis::linear(label("void_ratio_final")),
            layers: ep,
            legend_low: false,
            secondary: None,
        },
        Panel {
            caption: None,
            x: Axis::linear(label("phi_mob_deg")),
            y: Axis::linear(label("aor_deg")),
            layers: aphi,
            legend_low: true,
            secondary: None,
        },
    ]
}
