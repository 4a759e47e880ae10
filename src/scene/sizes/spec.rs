//! How a job gives its size distribution (docs/physics.md#size-distributions): a table of
//! classes with mass or number fractions, or a named continuous law cut into classes.
//! Parsed by hand from JSON so that every error names the field and the index at fault.

use super::law::Law;
use crate::scene::grain::GrainSpec;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value, json};

/// What a fraction counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Basis {
    /// The fraction of the sample's mass (LIGGGHTS `massbased`).
    #[default]
    Mass,
    /// The fraction of the sample's grains (`numberbased`).
    Number,
}

impl Basis {
    pub fn name(self) -> &'static str {
        match self {
            Self::Mass => "mass",
            Self::Number => "number",
        }
    }
}

/// A class's size: a factor on its grain, or the diameter of the sphere of its volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Size {
    Scale(f64),
    /// m.
    Diameter(f64),
}

/// One class of a table.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassSpec {
    /// The class's grain; `None`: the job's grain.
    pub grain: Option<GrainSpec>,
    /// `None`: the grain at its own size.
    pub size: Option<Size>,
    /// The class's weight in the basis (normalised over the table).
    pub fraction: f64,
}

/// A job's size distribution as written.
#[derive(Clone, Debug, PartialEq)]
pub enum SizeSpec {
    Table {
        basis: Basis,
        classes: Vec<ClassSpec>,
    },
    /// A continuous law over the size (a scale of the job's grain, or a diameter in m with
    /// `"unit": "m"`), cut to `[min, max]` and into `bins` classes equal in `ln d`.
    Law {
        basis: Basis,
        law: Law,
        diameters: bool,
        min: f64,
        max: f64,
        bins: usize,
    },
}

/// The most classes a law is cut into (each class is a template of the world).
pub const MAX_BINS: usize = 64;

impl SizeSpec {
    pub fn basis(&self) -> Basis {
        match self {
            Self::Table { basis, .. } | Self::Law { basis, .. } => *basis,
        }
    }

    /// Parses a job's `sizes` value.
    pub fn from_value(v: &Value) -> Result<Self, String> {
        let at = "sizes";
        let o = v.as_object().ok_or_else(|| {
            format!("{at} must be an object with \"classes\" or \"law\", got {v}")
        })?;
        let basis = match o.get("basis") {
            None => Basis::Mass,
            Some(Value::String(s)) if s == "mass" => Basis::Mass,
            Some(Value::String(s)) if s == "number" => Basis::Number,
            Some(other) => {
                return Err(format!(
                    "{at}.basis must be \"mass\" or \"number\", got {other}"
                ));
            }
        };
        match (o.get("classes"), o.get("law")) {
            (Some(_), Some(_)) => Err(format!(
                "{at}: give \"classes\" (a table) or \"law\" (a continuous law), not both"
            )),
            (Some(c), None) => {
                only_keys(o, &["basis", "classes"], at)?;
                let list = c
                    .as_array()
                    .ok_or_else(|| format!("{at}.classes must be a list, got {c}"))?;
                if list.is_empty() {
                    return Err(format!("{at}.classes must hold at least one class"));
                }
                let classes = list
                    .iter()
                    .enumerate()
                    .map(|(i, c)| class(c, &format!("{at}.classes[{i}]")))
                    .collect::<Result<Vec<_>, _>>()?;
                if classes.iter().all(|c| c.fraction == 0.0) {
                    return Err(format!(
                        "{at}.classes: every fraction is 0; give each class its share"
                    ));
                }
                Ok(Self::Table { basis, classes })
            }
            (None, Some(_)) => {
                let law = Law::from_object(o, at)?;
                let mut keys = vec!["basis", "law", "unit", "min", "max", "bins"];
                keys.extend(law.keys());
                only_keys(o, &keys, at)?;
                let diameters = match o.get("unit") {
                    None => false,
                    Some(Value::String(s)) if s == "scale" => false,
                    Some(Value::String(s)) if s == "m" => true,
                    Some(other) => {
                        return Err(format!(
                            "{at}.unit must be \"scale\" (of the job's grain) or \"m\" (a diameter), got {other}"
                        ));
                    }
                };
                let min = positive(o, "min", at)?;
                let max = positive(o, "max", at)?;
                if max <= min {
                    return Err(format!("{at}: max ({max}) must be above min ({min})"));
                }
                let bins = match o.get("bins") {
                    Some(Value::Number(n)) if n.as_u64().is_some_and(|b| b >= 1) => {
                        n.as_u64().expect("checked") as usize
                    }
                    Some(other) => {
                        return Err(format!(
                            "{at}.bins must be a whole number of classes >= 1, got {other}"
                        ));
                    }
                    None => return Err(format!("{at}.bins is missing (the number of classes)")),
                };
                if bins > MAX_BINS {
                    return Err(format!(
                        "{at}.bins is {bins}: at most {MAX_BINS} classes (each is a template of the world)"
                    ));
                }
                Ok(Self::Law {
                    basis,
                    law,
                    diameters,
                    min,
                    max,
                    bins,
                })
            }
            (None, None) => Err(format!(
                "{at} must have \"classes\" (a table of classes) or \"law\" (\"log-normal\" or \"rosin-rammler\")"
            )),
        }
    }

    /// The canonical JSON of the spec (the stored job's `sizes`).
    pub fn to_value(&self) -> Value {
        match self {
            Self::Table { basis, classes } => json!({
                "basis": basis.name(),
                "classes": classes.iter().map(|c| {
                    let mut o = Map::new();
                    if let Some(g) = &c.grain {
                        o.insert("grain".into(), g.to_value());
                    }
                    match c.size {
                        Some(Size::Scale(s)) => { o.insert("scale".into(), json!(s)); }
                        Some(Size::Diameter(d)) => { o.insert("diameter".into(), json!(d)); }
                        None => {}
                    }
                    o.insert("fraction".into(), json!(c.fraction));
                    Value::Object(o)
                }).collect::<Vec<_>>(),
            }),
            Self::Law {
                basis,
                law,
                diameters,
                min,
                max,
                bins,
            } => {
                let mut o = Map::new();
                o.insert("basis".into(), json!(basis.name()));
                law.write(&mut o);
                o.insert("unit".into(), json!(if *diameters { "m" } else { "scale" }));
                o.insert("min".into(), json!(min));
                o.insert("max".into(), json!(max));
                o.insert("bins".into(), json!(bins));
                Value::Object(o)
            }
        }
    }
}

impl SizeSpec {
    /// A short label for tables: the classes' count, their sizes' span and the basis
    /// (`3 classes x0.577-x1.73 by mass`), or the law.
    pub fn label(&self) -> String {
        let span = |lo: f64, hi: f64, unit: &str| {
            if unit == "m" {
                format!("{lo:.3}-{hi:.3} m")
            } else {
                format!("x{lo:.3}-x{hi:.3}")
            }
        };
        match self {
            Self::Table { basis, classes } => {
                let scales: Vec<f64> = classes
                    .iter()
                    .filter_map(|c| match (c.size, &c.grain) {
                        (Some(Size::Scale(s)), None) => Some(s),
                        (None, None) => Some(1.0),
                        _ => None,
                    })
                    .collect();
                let n = classes.len();
                let what = if n == 1 { "class" } else { "classes" };
                if scales.len() == n && n > 1 {
                    let lo = scales.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = scales.iter().copied().fold(0.0, f64::max);
                    format!("{n} {what} {} by {}", span(lo, hi, ""), basis.name())
                } else {
                    format!("{n} {what} by {}", basis.name())
                }
            }
            Self::Law {
                basis,
                law,
                diameters,
                min,
                max,
                bins,
            } => {
                let name = match law {
                    Law::LogNormal { .. } => "log-normal",
                    Law::RosinRammler { .. } => "Rosin-Rammler",
                };
                let unit = if *diameters { "m" } else { "" };
                format!(
                    "{name} {} in {bins} by {}",
                    span(*min, *max, unit),
                    basis.name()
                )
            }
        }
    }

    /// The label of a stored job's `sizes` value (the value itself when it does not parse).
    pub fn label_of(v: &Value) -> String {
        match Self::from_value(v) {
            Ok(s) => s.label(),
            Err(_) => v.to_string(),
        }
    }
}

fn class(v: &Value, at: &str) -> Result<ClassSpec, String> {
    let o = v
        .as_object()
        .ok_or_else(|| format!("{at} must be an object with a \"fraction\", got {v}"))?;
    only_keys(o, &["grain", "scale", "diameter", "fraction"], at)?;
    let grain = o
        .get("grain")
        .map(|g| GrainSpec::from_value(g, &format!("{at}.grain")))
        .transpose()?;
    let size = match (o.contains_key("scale"), o.contains_key("diameter")) {
        (true, true) => {
            return Err(format!("{at}: give \"scale\" or \"diameter\", not both"));
        }
        (true, false) => Some(Size::Scale(positive(o, "scale", at)?)),
        (false, true) => Some(Size::Diameter(positive(o, "diameter", at)?)),
        (false, false) => None,
    };
    let fraction = match o.get("fraction") {
        Some(Value::Number(n)) => n.as_f64().expect("a JSON number"),
        Some(other) => return Err(format!("{at}.fraction must be a number, got {other}")),
        None => return Err(format!("{at}.fraction is missing")),
    };
    if !(fraction.is_finite() && fraction >= 0.0) {
        return Err(format!("{at}.fraction must be >= 0, got {fraction}"));
    }
    Ok(ClassSpec {
        grain,
        size,
        fraction,
    })
}

/// A positive finite number at `o[key]`.
pub(super) fn positive(o: &Map<String, Value>, key: &str, at: &str) -> Result<f64, String> {
    match o.get(key) {
        Some(Value::Number(n)) => {
            let x = n.as_f64().expect("a JSON number");
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(format!("{at}.{key} must be positive, got {x}"))
            }
        }
        Some(other) => Err(format!("{at}.{key} must be a positive number, got {other}")),
        None => Err(format!("{at}.{key} is missing")),
    }
}

fn only_keys(o: &Map<String, Value>, keys: &[&str], at: &str) -> Result<(), String> {
    match o.keys().find(|k| !keys.contains(&k.as_str())) {
        Some(k) => Err(format!(
            "{at}: unknown field \"{k}\" (expected one of: {})",
            keys.join(", ")
        )),
        None => Ok(()),
    }
}

impl Serialize for SizeSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_value().serialize(s)
    }
}

impl<'de> Deserialize<'de> for SizeSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Self::from_value(&v).map_err(serde::de::Error::custom)
    }
}
