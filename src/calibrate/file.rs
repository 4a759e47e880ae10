//! The calibration file (`calibrations/*.json`): a base job, the parameters to calibrate
//! (JSON paths into the filled job, with bounds and a tolerance), the measured targets and
//! the design's sizes. Unknown keys are refused at every level; a mistake names the file,
//! the JSON path inside it and what was expected, as for campaign files.

use super::{Parameter, Settings, Target};
use crate::campaign::spec::{MAX_JOBS, check_name};
use crate::campaign::{CampaignError, read_file};
use crate::json_path;
use crate::run::Job;
use serde::Deserialize;
use serde_json::{Map, Value};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: String,
    #[serde(default)]
    description: String,
    base: Value,
    parameters: Vec<RawParameter>,
    targets: Vec<RawTarget>,
    seeds_per_point: u32,
    #[serde(default)]
    initial_points: Option<u32>,
    #[serde(default)]
    points_per_round: Option<u32>,
    #[serde(default)]
    confirm_seeds: Option<u32>,
    budget_runs: u32,
    #[serde(default = "default_validation_seeds")]
    validation_seeds: u32,
    #[serde(default = "default_seed")]
    seed: u64,
    /// Job seeds are `first_job_seed`, `first_job_seed + 1`, ... in the order the rounds
    /// ask for runs, so that every run of the calibration has a fresh seed.
    #[serde(default = "default_seed")]
    first_job_seed: u64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    path: String,
    min: f64,
    max: f64,
    tolerance: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    metric: String,
    mean: f64,
    sd: f64,
    n: u32,
    #[serde(default = "default_weight")]
    weight: f64,
}

fn default_validation_seeds() -> u32 {
    10
}
fn default_seed() -> u64 {
    1
}
fn default_weight() -> f64 {
    1.0
}

/// A checked calibration file.
#[derive(Clone, Debug)]
pub struct CalibrationFile {
    pub name: String,
    pub description: String,
    /// The file as the user named it, and its text.
    pub file: String,
    pub content: String,
    /// The base job with its defaults filled in (no seed): every calibrated path exists
    /// in it.
    pub base: Map<String, Value>,
    pub settings: Settings,
    pub validation_seeds: u32,
    pub first_job_seed: u64,
    pub warnings: Vec<String>,
}

impl CalibrationFile {
    /// The calibrated parameters' JSON paths, in file order.
    pub fn paths(&self) -> Vec<String> {
        self.settings
            .parameters
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }
}

/// Reads and checks a calibration file.
pub fn load(path: &std::path::Path) -> Result<CalibrationFile, CampaignError> {
    let (file, text) = read_file(path, "calibration")?;
    parse(&file, &text)
}

/// Checks the text of calibration file `file`.
pub fn parse(file: &str, text: &str) -> Result<CalibrationFile, CampaignError> {
    let err = |path: &str, message: String| CampaignError {
        file: file.to_string(),
        path: path.to_string(),
        message,
    };
    if let Some(path) = crate::json_keys::first_duplicate(text) {
        return Err(err(&path, crate::json_keys::duplicate_message(&path)));
    }
    let raw: RawFile = serde_json::from_str(text).map_err(|e| err("", e.to_string()))?;
    check_name(&raw.name).map_err(|m| err("name", m))?;
    crate::campaign::spec::check_description(&raw.description)
        .map_err(|m| err("description", m))?;
    for (path, runs) in [
        ("budget_runs", raw.budget_runs),
        ("validation_seeds", raw.validation_seeds),
    ] {
        if runs as usize > MAX_JOBS {
            return Err(err(
                path,
                format!("{runs} runs is more than the {MAX_JOBS} a calibration may have"),
            ));
        }
    }
    let base = filled_base(&raw.base).map_err(|(p, m)| err(&p, m))?;
    let count = raw.parameters.len();
    if !(1..=4).contains(&count) {
        return Err(err(
            "parameters",
            format!("a calibration takes one to four parameters, got {count}"),
        ));
    }
    let mut parameters = Vec::new();
    for (i, p) in raw.parameters.iter().enumerate() {
        let at = format!("parameters[{i}]");
        check_parameter(&base, p).map_err(|m| err(&at, m))?;
        if parameters.iter().any(|q: &Parameter| q.name == p.path) {
            return Err(err(&at, format!("{} is calibrated twice", p.path)));
        }
        parameters.push(Parameter {
            name: p.path.clone(),
            lo: p.min,
            hi: p.max,
            tolerance: p.tolerance,
        });
    }
    if raw.targets.is_empty() {
        return Err(err("targets", "at least one target is needed".into()));
    }
    let mut targets = Vec::new();
    for (i, t) in raw.targets.iter().enumerate() {
        check_target(t).map_err(|m| err(&format!("targets[{i}]"), m))?;
        targets.push(Target {
            metric: t.metric.clone(),
            mean: t.mean,
            sd: t.sd,
            n: t.n,
            weight: t.weight,
        });
    }
    let d = count as u32;
    let settings = Settings {
        parameters,
        targets,
        seeds_per_point: raw.seeds_per_point,
        initial_points: raw.initial_points.unwrap_or(4 * d + 2),
        points_per_round: raw.points_per_round.unwrap_or(d.max(2)),
        confirm_seeds: raw.confirm_seeds.unwrap_or(2 * raw.seeds_per_point),
        budget_runs: raw.budget_runs,
        seed: raw.seed,
    };
    check_sizes(&settings).map_err(|(p, m)| err(p, m))?;
    if raw.validation_seeds == 1 {
        return Err(err(
            "validation_seeds",
            "Welch's test needs at least 2 validation runs (0 skips the validation)".into(),
        ));
    }
    Ok(CalibrationFile {
        name: raw.name,
        description: raw.description,
        file: file.to_string(),
        content: text.to_string(),
        warnings: dependent_defaults(&raw.base, &settings),
        base,
        settings,
        validation_seeds: raw.validation_seeds,
        first_job_seed: raw.first_job_seed,
    })
}

/// The base job as the runs will see it: parsed with its defaults, every field written
/// out, so that a calibrated path can be checked to exist (a typo is not a new key).
fn filled_base(base: &Value) -> Result<Map<String, Value>, (String, String)> {
    let at = |m: String| ("base".to_string(), m);
    let Value::Object(o) = base else {
        return Err(at("base must be a job object".into()));
    };
    if o.contains_key("seed") {
        return Err((
            "base.seed".into(),
            "seeds come from the calibration's rounds: remove base.seed".into(),
        ));
    }
    if !o.contains_key("device") {
        return Err(at(
            "base needs a device (plane-strain or axisymmetric)".into()
        ));
    }
    let job: Job = serde_json::from_value(base.clone()).map_err(|e| at(e.to_string()))?;
    job.filled().map_err(at)?;
    let Value::Object(mut filled) = serde_json::to_value(&job).expect("plain data") else {
        unreachable!("a job serialises to an object")
    };
    filled.remove("seed");
    Ok(filled)
}

fn check_parameter(base: &Map<String, Value>, p: &RawParameter) -> Result<(), String> {
    let root = Value::Object(base.clone());
    match json_path::get(&root, &p.path) {
        None => {
            return Err(format!(
                "path: {} is not in the job (with its defaults filled in); e.g. contact.phi_pp.normal.mean, contact.phi_pw.fixed",
                p.path
            ));
        }
        Some(Value::Number(_)) => {}
        Some(other) => {
            return Err(format!(
                "path: {} holds {other}, not a number: name a number inside it",
                p.path
            ));
        }
    }
    if p.path == "seed" || p.path == "device" {
        return Err(format!("path: {} cannot be calibrated", p.path));
    }
    if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
        return Err(format!(
            "min/max: need finite min < max, got [{}, {}]",
            p.min, p.max
        ));
    }
    if !(p.tolerance.is_finite() && p.tolerance > 0.0 && p.tolerance < p.max - p.min) {
        return Err(format!(
            "tolerance: must be > 0 and below the width of the bounds ({}), got {}",
            p.max - p.min,
            p.tolerance
        ));
    }
    // Both ends must make a valid job: the job's own check names the field and its bounds.
    for end in [p.min, p.max] {
        let mut v = root.clone();
        json_path::set(&mut v, &p.path, Value::from(end))?;
        let job: Job = serde_json::from_value(v).map_err(|e| format!("{} = {end}: {e}", p.path))?;
        job.filled()
            .map_err(|e| format!("{} = {end} is not a valid job: {e}", p.path))?;
    }
    Ok(())
}

fn check_target(t: &RawTarget) -> Result<(), String> {
    let metrics = crate::store::numeric_columns();
    if !metrics.contains(&t.metric.as_str()) {
        return Err(format!(
            "metric: {:?} is not a numeric result column; one of {}",
            t.metric,
            metrics.join(", ")
        ));
    }
    if !t.mean.is_finite() {
        return Err(format!("mean: must be finite, got {}", t.mean));
    }
    if !(t.sd.is_finite() && t.sd > 0.0) {
        return Err(format!("sd: must be > 0, got {}", t.sd));
    }
    if t.n == 0 {
        return Err("n: the measurement's sample size must be at least 1".into());
    }
    if !(t.weight.is_finite() && t.weight > 0.0) {
        return Err(format!("weight: must be > 0, got {}", t.weight));
    }
    Ok(())
}

fn check_sizes(s: &Settings) -> Result<(), (&'static str, String)> {
    if s.seeds_per_point < 2 {
        return Err((
            "seeds_per_point",
            format!(
                "at least 2 seeds per point are needed to see the runs' scatter, got {}",
                s.seeds_per_point
            ),
        ));
    }
    let d = s.parameters.len() as u32;
    if s.initial_points < d + 1 {
        return Err((
            "initial_points",
            format!(
                "at least {} points (parameters + 1) are needed, got {}",
                d + 1,
                s.initial_points
            ),
        ));
    }
    if s.points_per_round == 0 {
        return Err(("points_per_round", "must be at least 1".into()));
    }
    if s.confirm_seeds < 2 {
        return Err(("confirm_seeds", "must be at least 2".into()));
    }
    let first = u64::from(s.initial_points) * u64::from(s.seeds_per_point);
    if u64::from(s.budget_runs) < first + u64::from(s.confirm_seeds) {
        return Err((
            "budget_runs",
            format!(
                "the first round ({} points x {} seeds) and the confirmation ({} seeds) need {} runs, the budget is {}",
                s.initial_points,
                s.seeds_per_point,
                s.confirm_seeds,
                first + u64::from(s.confirm_seeds),
                s.budget_runs
            ),
        ));
    }
    Ok(())
}

/// Defaults that follow a calibrated value: `phi_gen` is the mean of `contact.phi_pp`
/// unless the base fixes it, so calibrating that friction would also change the sample.
fn dependent_defaults(base: &Value, s: &Settings) -> Vec<String> {
    let moves_phi_pp = s
        .parameters
        .iter()
        .any(|p| p.name.starts_with("contact.phi_pp"));
    let fixed = base.get("phi_gen").is_some();
    if moves_phi_pp && !fixed {
        vec!["phi_gen defaults to the mean of contact.phi_pp, so each calibrated friction also generates a different initial sample; set base.phi_gen to calibrate on one generation".into()]
    } else {
        Vec::new()
    }
}
