//! A scene's grain (docs/physics.md#grains-as-data): its shape model, the four-sphere clump
//! or any union of spheres (docs/physics.md#the-grain), or a potential particle
//! (docs/physics.md#the-potential-particle), resolved from the job's [`GrainSpec`] once per
//! process. Everything downstream (the time step, the loss rules, the cloud, the
//! measurements) reads the grain from here.

pub mod file;
pub mod indices;
pub mod spec;

pub use file::{inline_grain_file, is_file_name, read_grain_file};
pub use indices::GrainIndices;
pub use spec::{BUILT_INS, GrainSpec};

use crate::dem::potential::{Plane, PotentialGrain, PotentialShape};
use crate::dem::shape::{JGS_CLUMP_RADIUS, check_members};
use crate::dem::{ClumpTemplate, Params, World};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::sync::{Arc, LazyLock, Mutex, OnceLock};

/// The shape model of a job's grains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// A rigid union of spheres (the study's four-sphere clump by default).
    #[default]
    Clump,
    /// A potential particle (`jgs-tetra-pp` by default).
    Potential,
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Self::Clump => "clump",
            Self::Potential => "potential",
        }
    }

    /// The grain of a job that names none.
    pub fn default_grain(self) -> &'static str {
        match self {
            Self::Clump => "jgs-tetra",
            Self::Potential => "jgs-tetra-pp",
        }
    }
}

/// A resolved grain: cheap to clone, the same for every job that describes it alike.
#[derive(Clone)]
pub struct Grain(Arc<Resolved>);

struct Resolved {
    name: String,
    model: Model,
    hash: String,
    /// The world's template: the clump, or a potential particle's tracking points with its
    /// mass properties.
    template: ClumpTemplate,
    potential: Option<PotentialGrain>,
    /// Computed on first use: the hull and the surface take a fraction of a second.
    indices: OnceLock<Result<GrainIndices, String>>,
}

impl std::fmt::Debug for Grain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Grain({} {})", self.0.name, self.0.hash)
    }
}

impl PartialEq for Grain {
    fn eq(&self, other: &Self) -> bool {
        self.0.hash == other.0.hash && self.0.name == other.0.name
    }
}

impl Grain {
    /// The grain of a job: `spec`, or `model`'s default when the job names none; the
    /// grain's own model must be `model`.
    pub fn resolve(spec: Option<&GrainSpec>, model: Model) -> Result<Self, String> {
        let default = GrainSpec::BuiltIn(model.default_grain().to_string());
        let spec = spec.unwrap_or(&default);
        static CACHE: LazyLock<Mutex<HashMap<String, Grain>>> =
            LazyLock::new(|| Mutex::new(HashMap::new()));
        let key = spec.to_value().to_string();
        let cached = CACHE.lock().expect("grain cache").get(&key).cloned();
        let grain = match cached {
            Some(g) => g,
            None => {
                let g = Self::build(spec)?;
                CACHE.lock().expect("grain cache").insert(key, g.clone());
                g
            }
        };
        if grain.model() != model {
            return Err(format!(
                "grain \"{}\" is a {} grain but the job's model is \"{}\": set \"model\": \"{}\"",
                grain.name(),
                grain.model().name(),
                model.name(),
                grain.model().name()
            ));
        }
        Ok(grain)
    }

    /// The default grain of `model` (always valid).
    pub fn default_of(model: Model) -> Self {
        Self::resolve(None, model).expect("the built-in grains are valid")
    }

    fn build(spec: &GrainSpec) -> Result<Self, String> {
        let (model, template, potential) = match spec {
            GrainSpec::BuiltIn(n) => match n.as_str() {
                "jgs-tetra" => (Model::Clump, ClumpTemplate::jgs_tetra(), None),
                "sphere" => (
                    Model::Clump,
                    ClumpTemplate::sphere(JGS_CLUMP_RADIUS).map_err(|e| e.to_string())?,
                    None,
                ),
                "jgs-tetra-pp" => {
                    let g = PotentialGrain::jgs_tetra_pp();
                    (Model::Potential, g.template.clone(), Some(g))
                }
                other => return Err(format!("unknown built-in grain \"{other}\"")),
            },
            GrainSpec::Spheres {
                name,
                spheres,
                volume,
                allow_disconnected,
            } => {
                let scaled = |s: f64| -> Vec<(Vector3<f64>, f64)> {
                    spheres
                        .iter()
                        .map(|m| (s * Vector3::new(m[0], m[1], m[2]), s * m[3]))
                        .collect()
                };
                let build = |members: &[(Vector3<f64>, f64)]| {
                    ClumpTemplate::from_spheres(name, members)
                        .map_err(|e| format!("grain \"{name}\": {e}"))
                };
                let given = scaled(1.0);
                check_members(&given, *allow_disconnected)
                    .map_err(|e| format!("grain \"{name}\": {e}"))?;
                let mut t = build(&given)?;
                if let Some(v) = volume {
                    // A union's volume scales with the cube of a uniform scaling.
                    t = build(&scaled((v / t.volume).cbrt()))?;
                }
                (Model::Clump, t, None)
            }
            GrainSpec::Potential {
                name,
                planes,
                r,
                big_r,
                k,
                points,
            } => {
                let shape = PotentialShape {
                    name: name.clone(),
                    planes: planes
                        .iter()
                        .map(|p| Plane {
                            normal: Vector3::new(p[0], p[1], p[2]),
                            distance: p[3],
                        })
                        .collect(),
                    r: *r,
                    big_r: *big_r,
                    k: *k,
                };
                shape
                    .validate()
                    .map_err(|e| format!("grain \"{name}\".potential: {e}"))?;
                let points: Vec<Vector3<f64>> = points
                    .iter()
                    .map(|p| Vector3::new(p[0], p[1], p[2]))
                    .collect();
                let g = PotentialGrain::new(shape, &points)
                    .map_err(|e| format!("grain \"{name}\": {e}"))?;
                (Model::Potential, g.template.clone(), Some(g))
            }
        };
        let hash = content_hash(&template, potential.as_ref());
        Ok(Self(Arc::new(Resolved {
            name: spec.name().to_string(),
            model,
            hash,
            template,
            potential,
            indices: OnceLock::new(),
        })))
    }

    pub fn name(&self) -> &str {
        &self.0.name
    }

    pub fn model(&self) -> Model {
        self.0.model
    }

    /// 16 hex digits of the SHA-256 of the grain's geometry (its members' or its shape's
    /// numbers, as bits): the same for a built-in and a file that describes it alike.
    pub fn hash(&self) -> &str {
        &self.0.hash
    }

    /// The template of the world's bodies (for a potential particle: its tracking points
    /// and mass properties).
    pub fn template(&self) -> &ClumpTemplate {
        &self.0.template
    }

    pub fn potential(&self) -> Option<&PotentialGrain> {
        self.0.potential.as_ref()
    }

    /// The grain's volume, m^3.
    pub fn volume(&self) -> f64 {
        self.0.template.volume
    }

    /// Radius of the sphere about the centre of mass that holds the whole grain (`r_clump`).
    pub fn circumscribed_radius(&self) -> f64 {
        super::circumscribed_radius(&self.0.template)
    }

    /// The radius an overlap is measured against (`Worst::ratio`): the smallest member
    /// sphere's of a clump, the rounding radius `r` of a potential particle.
    pub fn contact_radius(&self) -> f64 {
        match &self.0.potential {
            Some(g) => g.shape.r,
            None => self.0.template.min_radius(),
        }
    }

    /// The grain's shape indices (docs/physics.md#shape-indices), computed once.
    pub fn indices(&self) -> Result<GrainIndices, String> {
        self.0
            .indices
            .get_or_init(|| match &self.0.potential {
                Some(g) => Ok(GrainIndices::of_potential(g)),
                None => GrainIndices::of_clump(&self.0.template),
            })
            .clone()
    }

    /// The grain scaled by `s` about its centre of mass (a size class), named
    /// `"{name} x{s}"`; `s = 1` is the grain itself. Clumps only: a potential particle's
    /// rounding and shadow sphere do not scale with a size class.
    pub fn scaled(&self, s: f64) -> Result<Self, String> {
        if s == 1.0 {
            return Ok(self.clone());
        }
        if self.0.potential.is_some() {
            return Err(format!(
                "grain \"{}\" is a potential particle: size classes scale clump grains only",
                self.0.name
            ));
        }
        let name = format!("{} x{}", self.0.name, s);
        let template = self.0.template.scaled(&name, s);
        let hash = content_hash(&template, None);
        Ok(Self(Arc::new(Resolved {
            name,
            model: self.0.model,
            hash,
            template,
            potential: None,
            indices: OnceLock::new(),
        })))
    }

    /// The diameter of the sphere of the grain's volume, m (the size a size class names).
    pub fn volume_diameter(&self) -> f64 {
        (6.0 * self.volume() / std::f64::consts::PI).cbrt()
    }

    /// An empty world of this grain (template 0).
    pub fn world(&self, params: Params) -> World {
        match &self.0.potential {
            Some(g) => World::potential(params, vec![g.clone()]),
            None => World::new(params, vec![self.0.template.clone()]),
        }
    }
}

fn content_hash(t: &ClumpTemplate, potential: Option<&PotentialGrain>) -> String {
    let mut h = Sha256::new();
    let mut put = |x: f64| h.update(x.to_bits().to_le_bytes());
    for m in &t.members {
        m.offset.iter().for_each(|&c| put(c));
        put(m.radius);
    }
    if let Some(g) = potential {
        let s = &g.shape;
        for p in &s.planes {
            p.normal.iter().for_each(|&c| put(c));
            put(p.distance);
        }
        [s.r, s.big_r, s.k].into_iter().for_each(&mut put);
    }
    h.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_model_and_a_wrong_model_is_named() {
        assert_eq!(Grain::default_of(Model::Clump).name(), "jgs-tetra");
        assert_eq!(Grain::default_of(Model::Potential).name(), "jgs-tetra-pp");
        let pp = GrainSpec::BuiltIn("jgs-tetra-pp".into());
        let e = Grain::resolve(Some(&pp), Model::Clump).unwrap_err();
        assert!(e.contains("set \"model\": \"potential\""), "{e}");
    }

    #[test]
    fn the_contact_radius_is_the_smallest_member_or_the_rounding() {
        let clump = Grain::default_of(Model::Clump);
        assert_eq!(clump.contact_radius(), crate::dem::shape::JGS_SPHERE_RADIUS);
        let pp = Grain::default_of(Model::Potential);
        assert_eq!(pp.contact_radius(), PotentialShape::jgs_tetra_pp().r);
        let r = clump.circumscribed_radius();
        // The members sit about the union's computed centre of mass, which the symmetric
        // tetrahedron has at its centre to ~1e-8 of the radius.
        assert!((r - JGS_CLUMP_RADIUS).abs() < 1e-9, "{r}");
    }
}
