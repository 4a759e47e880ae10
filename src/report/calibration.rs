//! `report --calibration NAME` (and the end of `calibrate`): the parameters' posterior
//! (mean, standard deviation, correlation), the targets against the simulated means at
//! the accepted point, the validation runs with Welch's test against each measurement,
//! the runs of each round and why the calibration stopped.

pub use super::format::Format;
use super::format::{grid, short};
use super::stats::{Summary, summarize};
use super::welch::{Welch, welch};
use crate::calibrate::{CalibrationRecord, RoundKind, StopReason, Warning};
use serde::Serialize;

/// The report as data (its JSON form).
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationReport<'a> {
    pub name: &'a str,
    pub file: &'a str,
    pub state: &'static str,
    pub stop: Option<StopReason>,
    pub runs_used: usize,
    pub parameters: Vec<ParameterRow>,
    pub correlation: Vec<Vec<f64>>,
    pub targets: Vec<TargetRow>,
    pub rounds: Vec<RoundRow>,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ParameterRow {
    pub path: String,
    pub accepted: Option<f64>,
    pub mean: f64,
    pub sd: f64,
    pub tolerance: f64,
    pub map: f64,
}

/// A target against the confirmation runs at the accepted point and, once run, the
/// validation runs (Welch's test of their mean against the measurement's).
#[derive(Clone, Debug, Serialize)]
pub struct TargetRow {
    pub metric: String,
    pub target: Summary,
    pub confirmed: Option<Summary>,
    pub validation: Option<Summary>,
    pub validation_welch: Option<Welch>,
}

#[derive(Clone, Debug, Serialize)]
pub struct RoundRow {
    pub round: u32,
    pub kind: RoundKind,
    pub points: usize,
    pub runs: usize,
    pub excluded: u32,
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
}

pub fn build(record: &CalibrationRecord) -> CalibrationReport<'_> {
    let post = record
        .outcome()
        .map(|o| o.posterior.clone())
        .or_else(|| record.summary.rounds.last().map(|r| r.posterior.clone()));
    let parameters = record
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| ParameterRow {
            path: p.name.clone(),
            accepted: record.outcome().map(|o| o.accepted[i]),
            mean: post.as_ref().map_or(f64::NAN, |s| s.mean[i]),
            sd: post.as_ref().map_or(f64::NAN, |s| s.sd[i]),
            tolerance: p.tolerance,
            map: post.as_ref().map_or(f64::NAN, |s| s.map[i]),
        })
        .collect();
    let confirm = record
        .rounds
        .iter()
        .rev()
        .find(|r| r.kind == RoundKind::Confirm)
        .and_then(|r| r.points.first());
    let targets = record
        .targets
        .iter()
        .enumerate()
        .map(|(t, target)| {
            let measured = Summary::measured(target.mean, target.sd, target.n as usize);
            let validation = record
                .validation
                .as_ref()
                .and_then(|v| summarize(&v.values[t]));
            TargetRow {
                metric: target.metric.clone(),
                target: measured,
                confirmed: confirm.and_then(|p| summarize(&p.values[t])),
                validation_welch: validation.as_ref().and_then(|v| welch(v, &measured)),
                validation,
            }
        })
        .collect();
    CalibrationReport {
        name: &record.name,
        file: &record.file,
        state: if record.is_done() { "done" } else { "running" },
        stop: record.outcome().map(|o| o.stop),
        runs_used: record.runs_in_all(),
        parameters,
        correlation: post.map(|p| p.correlation).unwrap_or_default(),
        targets,
        rounds: round_rows(record),
        warnings: warnings(record),
    }
}

fn round_rows(record: &CalibrationRecord) -> Vec<RoundRow> {
    record
        .rounds
        .iter()
        .zip(&record.summary.rounds)
        .map(|(r, s)| RoundRow {
            round: r.round,
            kind: r.kind,
            points: r.points.len(),
            runs: r.points.iter().map(|p| p.keys.len()).sum(),
            excluded: r.points.iter().map(|p| p.excluded).sum(),
            mean: s.posterior.mean.clone(),
            sd: s.posterior.sd.clone(),
        })
        .collect()
}

fn warnings(record: &CalibrationRecord) -> Vec<String> {
    let mut out = record.file_warnings.clone();
    let warnings = record.outcome().map(|o| &o.warnings[..]);
    for w in warnings.unwrap_or_default() {
        out.push(match w {
            Warning::TargetOutsideResponses { metric, target, seen_min, seen_max } => format!(
                "the target {metric} = {target} lies outside every simulated mean seen ([{}, {}]): widen the bounds or check the model",
                short(*seen_min),
                short(*seen_max)
            ),
            Warning::SeveralModes { parameter, modes, masses } => format!(
                "{parameter}: the posterior has {} separated modes (at {}; mass {}): the parameters are not unique",
                modes.len(),
                list(modes),
                list(masses)
            ),
            Warning::SeveralJointModes { parameters, modes, masses } => format!(
                "{}: the joint posterior has {} separated modes (at {}; mass {}): the parameters are not unique",
                parameters.join(" and "),
                modes.len(),
                modes.iter().map(|m| format!("({})", list(m))).collect::<Vec<_>>().join(", "),
                list(masses)
            ),
            Warning::ConfirmationDisagrees { metric, target, simulated, combined_se, runs } => format!(
                "{metric}: the confirmation's mean {} over {runs} runs differs from the target {} by more than 3 combined standard errors ({})",
                short(*simulated),
                short(*target),
                short(*combined_se)
            ),
        });
    }
    out
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ")
}

/// The report in `format` (CSV is not offered: the report is several tables).
pub fn render(record: &CalibrationRecord, format: Format) -> anyhow::Result<String> {
    let report = build(record);
    let md = match format {
        Format::Json => return Ok(serde_json::to_string_pretty(&report)? + "\n"),
        Format::Csv => anyhow::bail!(
            "a calibration report is several tables: use --format table, markdown or json (export --campaign {} has its runs as CSV)",
            record.name
        ),
        Format::Markdown => true,
        Format::Table => false,
    };
    Ok(text(&report, md))
}

fn text(r: &CalibrationReport<'_>, md: bool) -> String {
    let stop = match r.stop {
        Some(StopReason::Converged) => {
            "converged: every parameter's posterior sd is under its tolerance, confirmed on fresh seeds"
        }
        Some(StopReason::Budget) => {
            "the run budget is spent before every sd came under its tolerance"
        }
        None => "running",
    };
    let mut out = format!(
        "calibration {} ({}): {}, {} runs\n\n",
        r.name, r.file, stop, r.runs_used
    );
    let header = strings(&["parameter", "accepted", "mean", "sd", "tolerance", "map"]);
    let rows: Vec<Vec<String>> = r
        .parameters
        .iter()
        .map(|p| {
            vec![
                p.path.clone(),
                p.accepted.map_or("-".into(), short),
                short(p.mean),
                short(p.sd),
                short(p.tolerance),
                short(p.map),
            ]
        })
        .collect();
    out += &grid(&header, &rows, md);
    if r.parameters.len() > 1 {
        out += "\nposterior correlation\n";
        let mut header = vec![String::new()];
        header.extend(r.parameters.iter().map(|p| p.path.clone()));
        let rows: Vec<Vec<String>> = r
            .parameters
            .iter()
            .zip(&r.correlation)
            .map(|(p, c)| {
                std::iter::once(p.path.clone())
                    .chain(c.iter().map(|v| format!("{v:.3}")))
                    .collect()
            })
            .collect();
        out += &grid(&header, &rows, md);
    }
    out += "\n";
    out += &targets_table(r, md);
    out += "\n";
    out += &rounds_table(r, md);
    for w in &r.warnings {
        out += &format!("\nwarning: {w}");
    }
    if !r.warnings.is_empty() {
        out += "\n";
    }
    out
}

fn targets_table(r: &CalibrationReport<'_>, md: bool) -> String {
    let header = strings(&[
        "metric",
        "target",
        "sd",
        "n",
        "confirmed",
        "sd",
        "n",
        "error",
        "validation",
        "sd",
        "n",
        "welch_p",
    ]);
    let cell = |s: &Option<Summary>, f: fn(&Summary) -> String| s.as_ref().map_or("-".into(), f);
    let rows: Vec<Vec<String>> = r
        .targets
        .iter()
        .map(|t| {
            vec![
                t.metric.clone(),
                short(t.target.mean),
                t.target.std.map_or("-".into(), short),
                t.target.n.to_string(),
                cell(&t.confirmed, |s| short(s.mean)),
                cell(&t.confirmed, |s| s.std.map_or("-".into(), short)),
                cell(&t.confirmed, |s| s.n.to_string()),
                t.confirmed
                    .as_ref()
                    .map_or("-".into(), |s| short(s.mean - t.target.mean)),
                cell(&t.validation, |s| short(s.mean)),
                cell(&t.validation, |s| s.std.map_or("-".into(), short)),
                cell(&t.validation, |s| s.n.to_string()),
                t.validation_welch
                    .map_or("-".into(), |w| format!("{:.3}", w.p)),
            ]
        })
        .collect();
    grid(&header, &rows, md)
}

fn rounds_table(r: &CalibrationReport<'_>, md: bool) -> String {
    let mut header = strings(&["round", "kind", "points", "runs", "excluded"]);
    for p in &r.parameters {
        header.push(format!("{} mean", p.path));
        header.push("sd".into());
    }
    let rows: Vec<Vec<String>> = r
        .rounds
        .iter()
        .map(|row| {
            let mut cells = vec![
                row.round.to_string(),
                format!("{:?}", row.kind).to_lowercase(),
                row.points.to_string(),
                row.runs.to_string(),
                row.excluded.to_string(),
            ];
            for (m, s) in row.mean.iter().zip(&row.sd) {
                cells.push(short(*m));
                cells.push(short(*s));
            }
            cells
        })
        .collect();
    grid(&header, &rows, md)
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}
