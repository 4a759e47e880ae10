//! Expansion: the cartesian product of the axes (in file order, the first axis outermost)
//! times the seeds, each job filled with its defaults and checked. Deterministic: the same
//! file gives the same jobs, keys and seeds, and editing one value only changes its jobs.

use super::canonical::{canonical_json, sha256_hex};
use super::error::CampaignError;
use super::spec::{Axis, CampaignSpec, Choice, Choices, MAX_JOBS, parse};
use crate::json_path;
use crate::run::Job;
use crate::scene::DeviceKind;
use serde_json::{Map, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One job of a campaign.
#[derive(Clone, Debug)]
pub struct ExpandedJob {
    /// SHA-256 of the filled job's canonical JSON.
    pub key: String,
    /// Jobs that would generate the same sample share it (they must not generate it at the
    /// same time in one process).
    pub sample_key: String,
    /// Place in the expansion order.
    pub position: usize,
    pub replicate: usize,
    pub seed: u64,
    /// The varied parameters' values, by path.
    pub params: BTreeMap<String, Value>,
    /// The filled job and its canonical JSON.
    pub job: Job,
    pub job_json: String,
}

/// A campaign file, expanded.
#[derive(Clone, Debug)]
pub struct Campaign {
    pub name: String,
    /// A campaign file's, or a calibration's runs.
    pub kind: crate::store::CampaignKind,
    pub description: String,
    /// SHA-256 of the file's text, and the text.
    pub file_hash: String,
    pub content: String,
    pub varying: Vec<String>,
    pub jobs: Vec<ExpandedJob>,
    /// The jobs' warnings, each once.
    pub warnings: Vec<String>,
}

impl Campaign {
    /// The campaign as the store registers it.
    pub fn registration(&self) -> crate::store::NewCampaign<'_> {
        crate::store::NewCampaign {
            name: &self.name,
            kind: self.kind,
            description: &self.description,
            file_hash: &self.file_hash,
            content: &self.content,
            varying: &self.varying,
            jobs: self
                .jobs
                .iter()
                .map(|j| crate::store::NewJob {
                    key: &j.key,
                    sample_key: &j.sample_key,
                    position: j.position,
                    replicate: j.replicate,
                    seed: j.seed,
                    params: &j.params,
                    job_json: &j.job_json,
                })
                .collect(),
        }
    }
}

/// Reads and expands a campaign file.
pub fn load(path: &std::path::Path) -> Result<Campaign, CampaignError> {
    let (file, text) = super::error::read_file(path, "campaign")?;
    expand(&file, &text)
}

/// Expands the text of campaign file `file`.
pub fn expand(file: &str, text: &str) -> Result<Campaign, CampaignError> {
    let spec = parse(file, text)?;
    let err = |path: &str, message: String| CampaignError {
        file: file.to_string(),
        path: path.to_string(),
        message,
    };
    let folder = folder_of(file);
    check_base(&spec.base, folder).map_err(|m| err("base", m))?;
    let count = job_count(&spec);
    if count > MAX_JOBS as u128 {
        return Err(err(
            "vary",
            format!(
                "the vary blocks and seeds make {count} jobs, more than the {MAX_JOBS} a campaign may have: split it into campaigns"
            ),
        ));
    }
    let mut combos = Vec::new();
    product(
        &spec,
        0,
        Value::Object(spec.base.clone()),
        Vec::new(),
        &mut combos,
    )
    .map_err(|(p, m)| err(&p, m))?;
    let mut jobs = Vec::new();
    let mut warnings = BTreeSet::new();
    for (mut value, picked) in combos {
        let device = device_of(&value).expect("product() resolved the device");
        blame_values(&spec.base, &picked, device, folder).map_err(|(p, m)| err(&p, m))?;
        if let Some(overrides) = spec.device_overrides.get(&device) {
            for (path, v) in overrides {
                let at = format!("device_overrides.{}.{path}", device.name());
                json_path::set(&mut value, path, v.clone()).map_err(|m| err(&at, m))?;
                probe(device, &[(path.clone(), v.clone())], folder).map_err(|m| err(&at, m))?;
            }
        }
        let mut params: BTreeMap<String, Value> = picked
            .iter()
            .flat_map(|(_, assigned)| assigned.iter().cloned())
            .collect();
        params.insert("device".into(), Value::String(device.name().into()));
        for (replicate, seed) in spec.seeds.seeds().into_iter().enumerate() {
            let mut v = value.clone();
            json_path::set(&mut v, "seed", Value::from(seed)).expect("an object");
            let describe = || {
                let list: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
                format!("the job {} seed={seed}", list.join(" "))
            };
            let (job, job_warnings) = job_from(v, folder)
                .and_then(|j| j.filled())
                .map_err(|m| err("vary", format!("{}: {m}", describe())))?;
            warnings.extend(job_warnings);
            let canonical = canonical_json(&serde_json::to_value(&job).expect("plain data"));
            jobs.push(ExpandedJob {
                key: sha256_hex(&canonical),
                sample_key: sample_key(&job),
                position: jobs.len(),
                replicate,
                seed,
                params: params.clone(),
                job,
                job_json: canonical,
            });
        }
    }
    let mut keys = BTreeSet::new();
    if let Some(dup) = jobs.iter().find(|j| !keys.insert(j.key.clone())) {
        return Err(err(
            "vary",
            format!(
                "two values give the same job ({:?}): list each value once",
                dup.params
            ),
        ));
    }
    Ok(Campaign {
        name: spec.name.clone(),
        kind: crate::store::CampaignKind::Campaign,
        description: spec.description.clone(),
        file_hash: sha256_hex(text),
        content: text.to_string(),
        varying: spec.varying(),
        jobs,
        warnings: warnings.into_iter().collect(),
    })
}

/// The folder a campaign file's relative paths (its grain files) are read from.
fn folder_of(file: &str) -> &Path {
    Path::new(file).parent().unwrap_or(Path::new(""))
}

/// A job from its JSON, with a grain file read from `folder` into it.
fn job_from(mut v: Value, folder: &Path) -> Result<Job, String> {
    crate::scene::grain::inline_grain_file(&mut v, folder)?;
    serde_json::from_value::<Job>(v).map_err(|e| e.to_string())
}

/// The values picked so far: (where in the file, the (path, value) pairs it set).
type Picked = Vec<(String, Vec<(String, Value)>)>;
type Combo = (Value, Picked);

fn product(
    spec: &CampaignSpec,
    axis_index: usize,
    job: Value,
    picked: Picked,
    out: &mut Vec<Combo>,
) -> Result<(), (String, String)> {
    let Some(axis) = spec.axes.get(axis_index) else {
        if device_of(&job).is_none() {
            return Err((
                "base.device".into(),
                "no device: set base.device or vary \"device\"".into(),
            ));
        }
        out.push((job, picked));
        return Ok(());
    };
    for choice in choices_for(axis, &job)? {
        let mut next = job.clone();
        let mut assigned = Vec::new();
        for (path, value) in axis.params.iter().zip(&choice.values) {
            json_path::set(&mut next, path, value.clone())
                .map_err(|m| (choice.source.clone(), m))?;
            assigned.push((path.clone(), value.clone()));
        }
        if axis.params.iter().any(|p| p == "device") && device_of(&next).is_none() {
            return Err((
                choice.source.clone(),
                format!(
                    "device must be {}, got {}",
                    EXPECTED_DEVICE,
                    json_path::get(&next, "device").unwrap_or(&Value::Null)
                ),
            ));
        }
        let mut picked = picked.clone();
        picked.push((choice.source.clone(), assigned));
        product(spec, axis_index + 1, next, picked, out)?;
    }
    Ok(())
}

/// How many jobs the product makes, counted per device without building one (a device
/// that is not known yet counts none of a per-device axis: expanding it is an error).
fn job_count(spec: &CampaignSpec) -> u128 {
    let mut by_device: Vec<(Option<DeviceKind>, u128)> =
        vec![(device_of(&Value::Object(spec.base.clone())), 1)];
    for axis in &spec.axes {
        let device_at = axis.params.iter().position(|p| p == "device");
        let mut next: Vec<(Option<DeviceKind>, u128)> = Vec::new();
        for (device, n) in by_device {
            match (&axis.choices, device_at) {
                (Choices::Same(list), Some(i)) => {
                    for c in list {
                        let d = serde_json::from_value(c.values[i].clone()).ok();
                        next.push((d, n));
                    }
                }
                (Choices::Same(list), None) => {
                    next.push((device, n.saturating_mul(list.len() as u128)));
                }
                (Choices::PerDevice(map), _) => {
                    let k = device.and_then(|d| map.get(&d)).map_or(0, Vec::len);
                    next.push((device, n.saturating_mul(k as u128)));
                }
            }
        }
        // Merged by device, so that the list stays as short as the devices.
        next.sort_by_key(|(d, _)| d.map(|d| d.name()));
        next.dedup_by(|b, a| {
            let same = a.0 == b.0;
            if same {
                a.1 = a.1.saturating_add(b.1);
            }
            same
        });
        by_device = next;
    }
    let seeds = spec.seeds.count() as u128;
    by_device
        .iter()
        .fold(0u128, |t, (_, n)| t.saturating_add(n.saturating_mul(seeds)))
}

fn choices_for<'a>(axis: &'a Axis, job: &Value) -> Result<&'a [Choice], (String, String)> {
    match &axis.choices {
        Choices::Same(list) => Ok(list),
        Choices::PerDevice(map) => {
            let device = device_of(job).ok_or_else(|| {
                (
                    format!("{}.per_device", axis.source),
                    "the device is not known yet: set base.device or vary \"device\" in an earlier block".into(),
                )
            })?;
            map.get(&device).map(Vec::as_slice).ok_or_else(|| {
                (
                    format!("{}.per_device", axis.source),
                    format!("no values for the {} device", device.name()),
                )
            })
        }
    }
}

const EXPECTED_DEVICE: &str = "\"plane-strain\" or \"axisymmetric\"";

fn device_of(job: &Value) -> Option<DeviceKind> {
    serde_json::from_value(json_path::get(job, "device")?.clone()).ok()
}

/// The base alone must be a valid job (with a stand-in device when it leaves it out).
fn check_base(base: &Map<String, Value>, folder: &Path) -> Result<(), String> {
    let mut v = Value::Object(base.clone());
    if !base.contains_key("device") {
        v["device"] = Value::String("plane-strain".into());
    }
    job_from(v, folder)?.filled().map(drop)
}

/// Each picked value on its own, in the base job on the device (a valid job, `check_base`):
/// the error then names the value's place in the file, not the job. The base, not a
/// default job, so that a value that needs one of the base's settings (a potential
/// particle's `potential_solver`) is judged with it.
fn blame_values(
    base: &Map<String, Value>,
    picked: &Picked,
    device: DeviceKind,
    folder: &Path,
) -> Result<(), (String, String)> {
    let mut start = Value::Object(base.clone());
    start["device"] = serde_json::to_value(device).expect("plain data");
    for (source, assigned) in picked {
        probe_on(start.clone(), assigned, folder).map_err(|m| (source.clone(), m))?;
    }
    Ok(())
}

/// `assigned` in a default job of `device`.
fn probe(device: DeviceKind, assigned: &[(String, Value)], folder: &Path) -> Result<(), String> {
    probe_on(
        serde_json::to_value(Job::new(device)).expect("plain data"),
        assigned,
        folder,
    )
}

fn probe_on(mut v: Value, assigned: &[(String, Value)], folder: &Path) -> Result<(), String> {
    for (path, value) in assigned {
        json_path::set(&mut v, path, value.clone())?;
    }
    let result = job_from(v, folder).and_then(|j| j.filled().map(drop));
    result.map_err(|detail| {
        let (path, value) = assigned
            .iter()
            .find(|(p, _)| detail.contains(p.rsplit('.').next().unwrap_or(p)))
            .unwrap_or(&assigned[0]);
        match expectation(path) {
            // The job's own check names the field (or a field within it), its bounds and the
            // value: keep it.
            _ if detail.starts_with(&format!("{path} "))
                || detail.starts_with(&format!("{path}.")) =>
            {
                detail
            }
            Some(expected) if assigned.len() == 1 || detail.contains(path.as_str()) => {
                format!("{path} must be {expected}, got {value}")
            }
            _ => format!("{path} = {value}: {detail}"),
        }
    })
}

/// What a parameter takes, for error messages.
fn expectation(path: &str) -> Option<&'static str> {
    Some(match path {
        "n_part" => "a positive integer",
        "rho" => "a positive density in kg/m^3",
        "wall_speed_factor" => "a positive number or \"instant\"",
        "device" => EXPECTED_DEVICE,
        "dt" => "a positive time step in s",
        "dt_fraction" => "a positive fraction of t_ref",
        "phi_gen" | "phi_gen_wall" => "an angle in [0, 90) degrees",
        "model" => "\"clump\"",
        "contact.kn" => "a positive stiffness in N/m",
        "contact.ks_over_kn" => "a ratio >= 0",
        "contact.model" => "\"linear\" or \"hertz-mindlin\"",
        "contact.grain_material" | "contact.wall_material" => {
            "{\"youngs_modulus\": Pa, \"poisson_ratio\": in (-1, 0.5)} or null"
        }
        "contact.grain_material.youngs_modulus" | "contact.wall_material.youngs_modulus" => {
            "a positive modulus in Pa"
        }
        "contact.grain_material.poisson_ratio" | "contact.wall_material.poisson_ratio" => {
            "a Poisson's ratio in (-1, 0.5)"
        }
        _ => return None,
    })
}

/// The sample cache's own key of the filled job (`run::generation_key`), shortened: jobs
/// with equal sample keys generate the very same sample.
fn sample_key(job: &Job) -> String {
    let (dt, _) = job.time_step();
    sha256_hex(&crate::run::generation_key(job, dt))[..16].to_string()
}
