//! How a job names its grain (docs/physics.md#grains-as-data): a built-in by name, or the
//! grain's own description, member spheres or a potential particle's planes. Parsed by hand
//! from JSON so that every error names the field and the index at fault.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value, json};

/// The grains the program knows by name.
pub const BUILT_INS: &[&str] = &["jgs-tetra", "sphere", "jgs-tetra-pp"];

/// A job's grain as written.
#[derive(Clone, Debug, PartialEq)]
pub enum GrainSpec {
    /// One of [`BUILT_INS`].
    BuiltIn(String),
    /// A rigid union of spheres, each `[x, y, z, r]` in m, in any frame (the centre of mass
    /// and the principal axes are computed).
    Spheres {
        name: String,
        spheres: Vec<[f64; 4]>,
        /// The union's volume, m^3: the spheres are scaled about the origin, centres and
        /// radii alike, until the union has it (the shape kept, the size set).
        volume: Option<f64>,
        /// Members that neither overlap nor touch are refused unless this is set.
        allow_disconnected: bool,
    },
    /// A potential particle: planes `[a, b, c, d]` (outward normal, distance from the
    /// origin), the rounding radius `r`, the shadow sphere's `R` and weight `k`, and the
    /// tracking points whose spheres stand for the grain in the measurements.
    Potential {
        name: String,
        planes: Vec<[f64; 4]>,
        r: f64,
        big_r: f64,
        k: f64,
        points: Vec<[f64; 3]>,
    },
}

impl GrainSpec {
    /// The grain's name: the built-in's, or the one its description gives.
    pub fn name(&self) -> &str {
        match self {
            Self::BuiltIn(n) => n,
            Self::Spheres { name, .. } | Self::Potential { name, .. } => name,
        }
    }

    /// The shape model the grain belongs to.
    pub fn model(&self) -> super::Model {
        match self {
            Self::BuiltIn(n) if n == "jgs-tetra-pp" => super::Model::Potential,
            Self::BuiltIn(_) | Self::Spheres { .. } => super::Model::Clump,
            Self::Potential { .. } => super::Model::Potential,
        }
    }

    /// Parses the `grain` value of a job (`at` names it in errors, e.g. `grain`).
    pub fn from_value(v: &Value, at: &str) -> Result<Self, String> {
        match v {
            Value::String(s) if BUILT_INS.contains(&s.as_str()) => Ok(Self::BuiltIn(s.clone())),
            Value::String(s) if super::file::is_file_name(s) => Err(format!(
                "{at}: the grain file \"{s}\" is read when its campaign or job file is: a stored job holds the grain itself"
            )),
            Value::String(s) => Err(format!(
                "{at}: unknown grain \"{s}\" (built-ins: {}; a grain file is a path ending in .json, read beside the campaign or job file)",
                BUILT_INS.join(", ")
            )),
            Value::Object(o) => Self::from_object(o, at),
            other => Err(format!(
                "{at} must be a built-in's name, a grain file's path or a grain object, got {other}"
            )),
        }
    }

    fn from_object(o: &Map<String, Value>, at: &str) -> Result<Self, String> {
        let name = match o.get("name") {
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(other) => {
                return Err(format!("{at}.name must be a non-empty string, got {other}"));
            }
            None => return Err(format!("{at}.name is missing: a grain needs a name")),
        };
        match (o.get("spheres"), o.get("potential")) {
            (Some(_), Some(_)) => Err(format!(
                "{at} has both \"spheres\" and \"potential\": a grain is one or the other"
            )),
            (Some(s), None) => {
                known_keys(o, &["name", "spheres", "volume", "allow_disconnected"], at)?;
                let volume = match o.get("volume") {
                    None => None,
                    Some(v) => match finite(v, &format!("{at}.volume"))? {
                        x if x > 0.0 => Some(x),
                        x => return Err(format!("{at}.volume must be positive, got {x} m^3")),
                    },
                };
                let allow_disconnected = match o.get("allow_disconnected") {
                    None => false,
                    Some(Value::Bool(b)) => *b,
                    Some(other) => {
                        return Err(format!(
                            "{at}.allow_disconnected must be true or false, got {other}"
                        ));
                    }
                };
                Ok(Self::Spheres {
                    name,
                    spheres: rows::<4>(s, &format!("{at}.spheres"), "[x, y, z, r]")?,
                    volume,
                    allow_disconnected,
                })
            }
            (None, Some(Value::Object(p))) => {
                known_keys(o, &["name", "potential"], at)?;
                let at = format!("{at}.potential");
                known_keys(p, &["planes", "r", "R", "k", "points"], &at)?;
                let number = |key: &str| -> Result<f64, String> {
                    p.get(key)
                        .ok_or_else(|| format!("{at}.{key} is missing"))
                        .and_then(|v| finite(v, &format!("{at}.{key}")))
                };
                let planes = p.get("planes").ok_or(format!("{at}.planes is missing"))?;
                let points = p.get("points").ok_or(format!(
                    "{at}.points is missing: a potential particle needs its tracking points (the measurements' spheres reach from each to the surface)"
                ))?;
                Ok(Self::Potential {
                    name,
                    planes: rows::<4>(planes, &format!("{at}.planes"), "[a, b, c, d]")?,
                    r: number("r")?,
                    big_r: number("R")?,
                    k: number("k")?,
                    points: rows::<3>(points, &format!("{at}.points"), "[x, y, z]")?,
                })
            }
            (None, Some(other)) => Err(format!("{at}.potential must be an object, got {other}")),
            (None, None) => Err(format!(
                "{at} needs \"spheres\" (a clump) or \"potential\" (a potential particle)"
            )),
        }
    }

    pub fn to_value(&self) -> Value {
        match self {
            Self::BuiltIn(n) => Value::String(n.clone()),
            Self::Spheres {
                name,
                spheres,
                volume,
                allow_disconnected,
            } => {
                let mut o = json!({"name": name, "spheres": spheres});
                if let Some(v) = volume {
                    o["volume"] = json!(v);
                }
                if *allow_disconnected {
                    o["allow_disconnected"] = Value::Bool(true);
                }
                o
            }
            Self::Potential {
                name,
                planes,
                r,
                big_r,
                k,
                points,
            } => json!({
                "name": name,
                "potential": {"planes": planes, "r": r, "R": big_r, "k": k, "points": points}
            }),
        }
    }
}

fn known_keys(o: &Map<String, Value>, known: &[&str], at: &str) -> Result<(), String> {
    match o.keys().find(|k| !known.contains(&k.as_str())) {
        Some(k) => Err(format!(
            "{at}: unknown field \"{k}\" (expected one of: {})",
            known.join(", ")
        )),
        None => Ok(()),
    }
}

fn finite(v: &Value, at: &str) -> Result<f64, String> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{at} must be a finite number, got {v}")),
    }
}

/// A non-empty list of rows of `N` finite numbers.
fn rows<const N: usize>(v: &Value, at: &str, form: &str) -> Result<Vec<[f64; N]>, String> {
    let list = v
        .as_array()
        .filter(|l| !l.is_empty())
        .ok_or_else(|| format!("{at} must be a non-empty list of {form}, got {v}"))?;
    list.iter()
        .enumerate()
        .map(|(i, row)| {
            let at = format!("{at}[{i}]");
            let cells = row
                .as_array()
                .filter(|c| c.len() == N)
                .ok_or_else(|| format!("{at} must be {form} ({N} numbers), got {row}"))?;
            let mut out = [0.0; N];
            for (j, c) in cells.iter().enumerate() {
                out[j] = finite(c, &format!("{at}[{j}]"))?;
            }
            Ok(out)
        })
        .collect()
}

impl Serialize for GrainSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_value().serialize(s)
    }
}

impl<'de> Deserialize<'de> for GrainSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Self::from_value(&v, "grain").map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_each_form() {
        for v in [
            json!("jgs-tetra"),
            json!({"name": "dimer", "spheres": [[0.0, 0.0, -0.002, 0.003], [0.0, 0.0, 0.002, 0.003]]}),
            json!({"name": "apart", "spheres": [[0.0, 0.0, 0.0, 0.001], [0.01, 0.0, 0.0, 0.001]], "allow_disconnected": true}),
            json!({"name": "sized", "spheres": [[0.0, 0.0, 0.0, 1.0]], "volume": 3.3304e-7}),
            json!({"name": "pp", "potential": {"planes": [[0.0, 0.0, 1.0, 0.001]], "r": 0.001, "R": 0.002, "k": 0.5, "points": [[0.0, 0.0, 0.0]]}}),
        ] {
            let spec = GrainSpec::from_value(&v, "grain").unwrap();
            assert_eq!(spec.to_value(), v);
        }
    }

    #[test]
    fn errors_name_the_field() {
        let cases = [
            (json!("cube"), "grain: unknown grain \"cube\""),
            (json!("../grains/x.json"), "is read when its campaign"),
            (json!({"spheres": [[0, 0, 0, 1]]}), "grain.name is missing"),
            (
                json!({"name": "a", "spheres": [[0, 0, 0]]}),
                "grain.spheres[0] must be [x, y, z, r] (4 numbers)",
            ),
            (
                json!({"name": "a", "spheres": [[0, 0, "x", 1]]}),
                "grain.spheres[0][2] must be a finite number",
            ),
            (
                json!({"name": "a", "spheres": []}),
                "grain.spheres must be a non-empty list",
            ),
            (
                json!({"name": "a", "spheres": [[0, 0, 0, 1]], "sphere": 1}),
                "grain: unknown field \"sphere\"",
            ),
            (json!({"name": "a"}), "needs \"spheres\""),
            (
                json!({"name": "a", "spheres": [[0, 0, 0, 1]], "volume": 0}),
                "grain.volume must be positive",
            ),
            (
                json!({"name": "a", "potential": {"planes": [[0, 0, 1, 1]], "r": 1, "R": 1, "k": 1}}),
                "grain.potential.points is missing",
            ),
            (
                json!({"name": "a", "potential": {"planes": [[0, 0, 1, 1]], "r": 1, "k": 1, "points": [[0, 0, 0]]}}),
                "grain.potential.R is missing",
            ),
        ];
        for (v, want) in cases {
            let e = GrainSpec::from_value(&v, "grain").unwrap_err();
            assert!(e.contains(want), "{v}: {e}");
        }
    }
}
