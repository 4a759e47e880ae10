//! The campaign file: a base job, the parameters that vary, the seeds. Unknown fields are
//! refused at every level; [`parse`] turns the file into checked [`Axis`] lists.

use super::error::CampaignError;
use crate::scene::DeviceKind;
use serde::Deserialize;
use serde_json::{Map, Value};
use std::collections::{BTreeMap, HashMap};

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: String,
    #[serde(default)]
    description: String,
    /// A job (the shape `simulate --job` takes), without `seed`.
    base: Value,
    #[serde(default)]
    vary: Vec<VaryBlock>,
    seeds: Value,
    /// Parameter paths set for every job of one device, after `vary`.
    #[serde(default)]
    device_overrides: HashMap<DeviceKind, Map<String, Value>>,
}

/// One axis of the cartesian product: one parameter (`param`) or several that move
/// together (`params`, each value a list), with one list of values (`values`) or one per
/// device (`per_device`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VaryBlock {
    param: Option<String>,
    params: Option<Vec<String>>,
    values: Option<Vec<Value>>,
    per_device: Option<HashMap<DeviceKind, Vec<Value>>>,
}

/// One value of an axis: a value per parameter, and where it stands in the file.
#[derive(Clone, Debug)]
pub struct Choice {
    pub source: String,
    pub values: Vec<Value>,
}

#[derive(Clone, Debug)]
pub enum Choices {
    Same(Vec<Choice>),
    PerDevice(HashMap<DeviceKind, Vec<Choice>>),
}

#[derive(Clone, Debug)]
pub struct Axis {
    /// `vary[i]`.
    pub source: String,
    pub params: Vec<String>,
    pub choices: Choices,
}

/// How replicate `r` gets its seed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SeedPolicy {
    /// Seeds `first`, `first + 1`, ...
    Count {
        count: usize,
        first: u64,
    },
    List(Vec<u64>),
}

impl SeedPolicy {
    /// How many seeds, without listing them.
    pub fn count(&self) -> usize {
        match self {
            Self::Count { count, .. } => *count,
            Self::List(list) => list.len(),
        }
    }

    pub fn seeds(&self) -> Vec<u64> {
        match self {
            Self::Count { count, first } => (0..*count as u64).map(|r| first + r).collect(),
            Self::List(list) => list.clone(),
        }
    }
}

/// A parsed, checked campaign file (jobs not yet built: see `expand`).
#[derive(Clone, Debug)]
pub struct CampaignSpec {
    pub name: String,
    pub description: String,
    pub base: Map<String, Value>,
    pub axes: Vec<Axis>,
    pub seeds: SeedPolicy,
    pub device_overrides: HashMap<DeviceKind, Map<String, Value>>,
}

impl CampaignSpec {
    /// Every parameter that varies, in file order (`device` included when it varies).
    pub fn varying(&self) -> Vec<String> {
        self.axes.iter().flat_map(|a| a.params.clone()).collect()
    }
}

/// A campaign's (or calibration's) name: letters, digits, '-', '_' or '.', so that it can
/// name the work folder and the Slurm job; starting with a letter or a digit (so never `.`
/// or `..`, which name folders already and no page's link could reach), and at most
/// [`MAX_NAME`] characters (a file name's limit is
/// 255 bytes, with `.work` and Slurm's job name added).
pub fn check_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if !ok {
        return Err(format!(
            "the name must be letters, digits, '-', '_' or '.', got {name:?}"
        ));
    }
    if name == "." || name == ".." {
        return Err(format!(
            "the name {name:?} is a folder's own name: use letters or digits too"
        ));
    }
    if !name.starts_with(|c: char| c.is_ascii_alphanumeric()) {
        return Err(format!(
            "the name must start with a letter or a digit (a leading '-' reads as a flag, a leading '.' hides its work folder), got {name:?}"
        ));
    }
    if name.len() > MAX_NAME {
        return Err(format!(
            "the name has {} characters, more than the {MAX_NAME} a name may have",
            name.len()
        ));
    }
    Ok(())
}

/// The longest campaign or calibration name.
pub const MAX_NAME: usize = 100;

/// The longest description a campaign or calibration file may have, in bytes: it is
/// stored with the campaign and sent with every status page.
pub const MAX_DESCRIPTION: usize = 64 * 1024;

/// Checks a description's size.
pub fn check_description(description: &str) -> Result<(), String> {
    if description.len() > MAX_DESCRIPTION {
        return Err(format!(
            "the description has {} bytes, more than the {MAX_DESCRIPTION} (64 KiB) a description may have",
            description.len()
        ));
    }
    Ok(())
}

/// Jobs per campaign at most (the study's largest series has 200; a sweep of a thousand
/// values on ten seeds is 10,000): refused before a single job is built.
pub const MAX_JOBS: usize = 100_000;

/// Parses the text of the campaign file `file`.
pub fn parse(file: &str, text: &str) -> Result<CampaignSpec, CampaignError> {
    let err = |path: &str, message: String| CampaignError {
        file: file.to_string(),
        path: path.to_string(),
        message,
    };
    if let Some(path) = crate::json_keys::first_duplicate(text) {
        return Err(err(&path, crate::json_keys::duplicate_message(&path)));
    }
    let raw: CampaignFile = serde_json::from_str(text).map_err(|e| err("", e.to_string()))?;
    check_name(&raw.name).map_err(|m| err("name", m))?;
    check_description(&raw.description).map_err(|m| err("description", m))?;
    let Value::Object(base) = raw.base else {
        return Err(err("base", "base must be a job object".into()));
    };
    if base.contains_key("seed") {
        return Err(err(
            "base.seed",
            "seeds come from the campaign's \"seeds\": remove base.seed".into(),
        ));
    }
    let seeds = seed_policy(&raw.seeds).map_err(|m| err("seeds", m))?;
    let mut axes = Vec::new();
    let mut seen: BTreeMap<String, String> = BTreeMap::new();
    for (i, block) in raw.vary.into_iter().enumerate() {
        let source = format!("vary[{i}]");
        let axis = axis_of(&source, block).map_err(|(p, m)| err(&p, m))?;
        for p in &axis.params {
            if p == "seed" {
                return Err(err(&source, "seed cannot vary: use \"seeds\"".into()));
            }
            if let Some(first) = seen.insert(p.clone(), source.clone()) {
                return Err(err(
                    &source,
                    format!("{p} already varies in {first}: vary each parameter in one block"),
                ));
            }
        }
        axes.push(axis);
    }
    for (device, overrides) in &raw.device_overrides {
        for path in overrides.keys() {
            if let Some(block) = seen.get(path) {
                return Err(err(
                    &format!("device_overrides.{}.{path}", device.name()),
                    format!("{path} also varies in {block}: set it in one place"),
                ));
            }
            if path == "device" || path == "seed" {
                return Err(err(
                    &format!("device_overrides.{}.{path}", device.name()),
                    format!("{path} cannot be overridden per device"),
                ));
            }
        }
    }
    Ok(CampaignSpec {
        name: raw.name,
        description: raw.description,
        base,
        axes,
        seeds,
        device_overrides: raw.device_overrides,
    })
}

/// Seeds per campaign at most: a typo such as `1e11` would otherwise expand into more jobs
/// than memory holds (the study's largest series has 100 seeds).
pub const MAX_SEEDS: usize = 100_000;

fn seed_policy(v: &Value) -> Result<SeedPolicy, String> {
    let expected = "seeds must be a count (e.g. 10), a list of seeds ([1, 2, 3]) or {\"count\": N, \"first\": S}";
    let policy = match v {
        Value::Number(n) => SeedPolicy::Count {
            count: n.as_u64().ok_or(expected)? as usize,
            first: 1,
        },
        Value::Array(items) => SeedPolicy::List(
            items
                .iter()
                .map(|s| s.as_u64().ok_or(expected))
                .collect::<Result<_, _>>()?,
        ),
        Value::Object(o) => {
            if let Some(k) = o.keys().find(|k| *k != "count" && *k != "first") {
                return Err(format!("unknown key \"{k}\": {expected}"));
            }
            SeedPolicy::Count {
                count: o.get("count").and_then(Value::as_u64).ok_or(expected)? as usize,
                first: o
                    .get("first")
                    .map_or(Some(1), Value::as_u64)
                    .ok_or(expected)?,
            }
        }
        _ => return Err(expected.into()),
    };
    if let SeedPolicy::Count { count, first } = policy {
        if count > MAX_SEEDS {
            return Err(format!(
                "seeds: a count of {count} is above the {MAX_SEEDS} seeds a campaign may have"
            ));
        }
        if first.checked_add(count as u64).is_none() {
            return Err(format!(
                "seeds: {count} seeds from {first} pass the largest seed, {}",
                u64::MAX
            ));
        }
    }
    let seeds = policy.seeds();
    if seeds.is_empty() {
        return Err("seeds: at least one seed is needed".into());
    }
    let mut sorted = seeds.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != seeds.len() {
        return Err("seeds: a seed is listed twice".into());
    }
    Ok(policy)
}

type BlockError = (String, String);

fn axis_of(source: &str, block: VaryBlock) -> Result<Axis, BlockError> {
    let at = |m: &str| (source.to_string(), m.to_string());
    let params = match (block.param, block.params) {
        (Some(p), None) => vec![p],
        (None, Some(ps)) if !ps.is_empty() => ps,
        (None, Some(_)) => return Err(at("params must name at least one parameter")),
        _ => {
            return Err(at(
                "give \"param\" (one parameter) or \"params\" (parameters that move together), not both nor neither",
            ));
        }
    };
    let paired = params.len() > 1;
    let tuples = |list: Vec<Value>, path: &str| -> Result<Vec<Choice>, BlockError> {
        if list.is_empty() {
            return Err((path.to_string(), "at least one value is needed".into()));
        }
        list.into_iter()
            .enumerate()
            .map(|(j, v)| {
                let source = format!("{path}[{j}]");
                let values = if paired {
                    match v {
                        Value::Array(items) if items.len() == params.len() => items,
                        other => {
                            return Err((
                                source,
                                format!(
                                    "expected a list of {} values ({}), got {other}",
                                    params.len(),
                                    params.join(", ")
                                ),
                            ));
                        }
                    }
                } else {
                    vec![v]
                };
                Ok(Choice { source, values })
            })
            .collect()
    };
    let choices = match (block.values, block.per_device) {
        (Some(values), None) => Choices::Same(tuples(values, &format!("{source}.values"))?),
        (None, Some(per_device)) => {
            if params.iter().any(|p| p == "device") {
                return Err(at("device cannot vary per device"));
            }
            let mut map = HashMap::new();
            for (device, values) in per_device {
                let path = format!("{source}.per_device.{}", device.name());
                map.insert(device, tuples(values, &path)?);
            }
            Choices::PerDevice(map)
        }
        _ => {
            return Err(at(
                "give \"values\" or \"per_device\" (a list of values for each device), not both nor neither",
            ));
        }
    };
    Ok(Axis {
        source: source.to_string(),
        params,
        choices,
    })
}
