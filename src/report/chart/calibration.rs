//! `chart calibration`: how a calibration converged (each parameter's posterior mean ± sd
//! after each round), the response of each target metric over each parameter (the point
//! means with their standard errors, the surrogate's mean ± sd, the measurement), and for
//! two parameters the posterior's 50 % and 90 % credible regions.

use super::figure::{Axis, Figure, Layer, Mark, Panel};
use super::labels::label;
use crate::calibrate::{CalibrationRecord, PosteriorGrid};

pub fn figure(record: &CalibrationRecord) -> Figure {
    let mut panels: Vec<Panel> = Vec::new();
    for (i, p) in record.parameters.iter().enumerate() {
        panels.push(convergence(record, i, &p.name, p.tolerance));
    }
    for (t, target) in record.targets.iter().enumerate() {
        for (i, _) in record.parameters.iter().enumerate() {
            panels.push(response(record, t, i, &target.metric));
        }
    }
    if let Some(grid) = &record.summary.grid {
        panels.push(posterior_map(record, grid));
    }
    let columns = if panels.len() > 1 { 2 } else { 1 };
    let rows = panels.len().div_ceil(columns) as u32;
    let runs = record.runs_in_all();
    let mut footer = vec![format!(
        "{runs} runs in {} rounds{}; error bars: posterior sd (convergence), standard error of the point mean (responses); band: the measurement's mean ± sd",
        record.rounds.len(),
        if record.validation.is_some() {
            " and the validation"
        } else {
            ""
        }
    )];
    footer.extend(record.file_warnings.iter().cloned());
    Figure {
        title: format!("calibration {}", record.name),
        panels,
        footer,
        columns,
        size: (1000, 120 + 380 * rows),
    }
}

fn convergence(record: &CalibrationRecord, i: usize, name: &str, tolerance: f64) -> Panel {
    let marks = record
        .summary
        .rounds
        .iter()
        .map(|r| Mark {
            x: f64::from(r.round),
            y: r.posterior.mean[i],
            err: Some(r.posterior.sd[i]),
            label: None,
        })
        .collect();
    let mut layers = vec![Layer::Marks {
        name: Some("posterior mean ± sd".into()),
        color: 0,
        marks,
        join: true,
    }];
    if let Some(o) = record.outcome() {
        layers.push(Layer::Band {
            name: Some(format!("accepted ± tolerance {tolerance}")),
            color: 2,
            lo: o.accepted[i] - tolerance,
            hi: o.accepted[i] + tolerance,
        });
    }
    Panel {
        caption: Some(format!("convergence of {}", label(name))),
        x: Axis::linear("round"),
        y: Axis::linear(label(name)),
        layers,
        legend_low: false,
        secondary: None,
    }
}

fn response(record: &CalibrationRecord, t: usize, i: usize, metric: &str) -> Panel {
    let parameter = &record.parameters[i].name;
    let target = &record.targets[t];
    let mut layers = surrogate(record, metric, parameter);
    let marks: Vec<Mark> = record
        .summary
        .observations
        .iter()
        .filter(|o| o.metric == metric)
        .map(|o| Mark {
            x: o.x[i],
            y: o.mean,
            err: Some(o.se),
            label: None,
        })
        .collect();
    layers.push(Layer::Marks {
        name: Some("runs' mean at a point".into()),
        color: 1,
        marks,
        join: false,
    });
    if let Some(v) = &record.validation
        && let Some(s) = crate::report::stats::summarize(&v.values[t])
    {
        layers.push(Layer::Marks {
            name: Some(format!("validation ({} runs, ± sd)", s.n)),
            color: 3,
            marks: vec![Mark {
                x: v.x[i],
                y: s.mean,
                err: s.std,
                label: None,
            }],
            join: false,
        });
    }
    layers.push(Layer::Band {
        name: Some(format!(
            "measured {} ± {} (n {})",
            target.mean, target.sd, target.n
        )),
        color: 2,
        lo: target.mean - target.sd,
        hi: target.mean + target.sd,
    });
    Panel {
        caption: Some(format!("{} over {}", label(metric), label(parameter))),
        x: Axis::linear(label(parameter)),
        y: Axis::linear(label(metric)),
        layers,
        legend_low: true,
        secondary: None,
    }
}

/// The surrogate's mean and mean ± sd along `parameter`.
fn surrogate(record: &CalibrationRecord, metric: &str, parameter: &str) -> Vec<Layer> {
    let mut layers = Vec::new();
    if let Some(c) = record
        .summary
        .curves
        .iter()
        .find(|c| c.metric == metric && c.parameter == parameter)
    {
        let line = |k: f64| -> Vec<(f64, f64)> {
            c.x.iter()
                .zip(c.mean.iter().zip(&c.sd))
                .map(|(&x, (&m, &s))| (x, m + k * s))
                .collect()
        };
        layers.push(Layer::Curve {
            name: Some("surrogate mean".into()),
            color: 0,
            points: line(0.0),
            dashed: false,
        });
        for k in [-1.0, 1.0] {
            layers.push(Layer::Curve {
                name: (k > 0.0).then(|| "surrogate ± sd".into()),
                color: 0,
                points: line(k),
                dashed: true,
            });
        }
    }
    layers
}

/// The cells inside the smallest regions holding 50 % and 90 % of the posterior.
fn posterior_map(record: &CalibrationRecord, grid: &PosteriorGrid) -> Panel {
    let mut cells: Vec<(f64, f64, f64)> = Vec::new();
    for (i, &x) in grid.x.iter().enumerate() {
        for (j, &y) in grid.y.iter().enumerate() {
            cells.push((x, y, grid.density[i][j]));
        }
    }
    cells.sort_by(|a, b| b.2.total_cmp(&a.2));
    let total: f64 = cells.iter().map(|c| c.2).sum();
    let (mut inner, mut outer, mut mass) = (Vec::new(), Vec::new(), 0.0);
    for (x, y, d) in cells {
        if mass < 0.5 * total {
            inner.push((x, y));
        } else if mass < 0.9 * total {
            outer.push((x, y));
        } else {
            break;
        }
        mass += d;
    }
    let mut layers = vec![
        Layer::Scatter {
            name: Some("90 % credible region".into()),
            color: 4,
            points: outer,
        },
        Layer::Scatter {
            name: Some("50 % credible region".into()),
            color: 0,
            points: inner,
        },
    ];
    if let Some(o) = record.outcome() {
        layers.push(Layer::Marks {
            name: Some("accepted".into()),
            color: 1,
            marks: vec![Mark {
                x: o.accepted[0],
                y: o.accepted[1],
                err: None,
                label: None,
            }],
            join: false,
        });
    }
    let (px, py) = (&record.parameters[0], &record.parameters[1]);
    Panel {
        caption: Some("posterior".into()),
        x: Axis::linear(label(&grid.x_parameter)).spanning(px.lo, px.hi),
        y: Axis::linear(label(&grid.y_parameter)).spanning(py.lo, py.hi),
        layers,
        legend_low: false,
        secondary: None,
    }
}
