//! The job: one JSON object that says everything about a run, the same shape everywhere
//! (`simulate --job`, campaign expansion, the store). Defaults fill what a job leaves out;
//! the stored job is the filled one (`Job::filled`, in `fill` with its checks).

use crate::dem::contact::hertz::{Elastic, Hertz};
use crate::dem::potential::Solver as PotentialSolver;
use crate::dem::{ContactModel, DampingRecipe, Distribution, SurfacePair};
use crate::measure::MeasureSettings;
use crate::scene::walls::Release;
use crate::scene::{DeviceGeometry, DeviceKind, Geometry, SleepSpec, StabilityChecks, StopRules};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

mod fill;

pub use crate::scene::{Grain, GrainMix, GrainSpec, Model, SizeSpec};

/// The moving wall's speed-up factor `V / V_ref`, or an instant release.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallSpeedFactor {
    Factor(f64),
    Instant,
}

impl Default for WallSpeedFactor {
    fn default() -> Self {
        Self::Factor(1.0)
    }
}

impl std::fmt::Display for WallSpeedFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Factor(v) => write!(f, "{v}"),
            Self::Instant => f.write_str("instant"),
        }
    }
}

impl std::str::FromStr for WallSpeedFactor {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "instant" {
            return Ok(Self::Instant);
        }
        s.parse::<f64>()
            .map(Self::Factor)
            .map_err(|_| format!("wall_speed_factor must be a number or \"instant\", got \"{s}\""))
    }
}

impl Serialize for WallSpeedFactor {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Factor(v) => s.serialize_f64(*v),
            Self::Instant => s.serialize_str("instant"),
        }
    }
}

impl<'de> Deserialize<'de> for WallSpeedFactor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Text(String),
        }
        match Raw::deserialize(d).map_err(|_| {
            serde::de::Error::custom("wall_speed_factor must be a number or \"instant\"")
        })? {
            Raw::Number(v) => Ok(Self::Factor(v)),
            Raw::Text(t) => t.parse().map_err(serde::de::Error::custom),
        }
    }
}

/// The contact block: stiffness, and friction and restitution as distributions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal stiffness of one contact, N/m.
    pub kn: f64,
    pub ks_over_kn: f64,
    /// Particle–particle friction angle, degrees.
    pub phi_pp: Distribution,
    /// Particle–wall friction angle, degrees.
    pub phi_pw: Distribution,
    pub e_n_pp: Distribution,
    pub e_n_pw: Distribution,
    pub damping: DampingRecipe,
    /// The law: `"linear"` (the study's, the default; left out of the job's JSON, and so of
    /// its key) or `"hertz-mindlin"` (docs/physics.md#hertz-mindlin).
    #[serde(skip_serializing_if = "LawName::is_linear")]
    pub model: LawName,
    /// Hertz–Mindlin: the grains' Young's modulus and Poisson's ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grain_material: Option<Elastic>,
    /// Hertz–Mindlin: the walls'; default: the grains'.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_material: Option<Elastic>,
}

/// The name of a contact law in a job.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawName {
    #[default]
    Linear,
    HertzMindlin,
}

impl LawName {
    pub fn is_linear(&self) -> bool {
        *self == Self::Linear
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::HertzMindlin => "hertz-mindlin",
        }
    }
}

impl Default for ContactSpec {
    /// The study's "measured" set (docs/physics.md#contact-properties), until real
    /// histograms exist.
    fn default() -> Self {
        let m = ContactModel::study_default();
        Self {
            kn: m.kn,
            ks_over_kn: m.ks_over_kn,
            phi_pp: m.particle_particle.friction_deg,
            phi_pw: m.particle_wall.friction_deg,
            e_n_pp: m.particle_particle.restitution,
            e_n_pw: m.particle_wall.restitution,
            damping: m.damping,
            model: LawName::Linear,
            grain_material: None,
            wall_material: None,
        }
    }
}

impl ContactSpec {
    pub fn model(&self) -> ContactModel {
        ContactModel {
            kn: self.kn,
            ks_over_kn: self.ks_over_kn,
            damping: self.damping,
            particle_particle: SurfacePair {
                friction_deg: self.phi_pp.clone(),
                restitution: self.e_n_pp.clone(),
            },
            particle_wall: SurfacePair {
                friction_deg: self.phi_pw.clone(),
                restitution: self.e_n_pw.clone(),
            },
            hertz: self.hertz(),
            friction_override_deg: None,
            wall_friction_override_deg: None,
        }
    }

    /// Hertz–Mindlin's constants, for a job that asks for the law (checked by `validate`).
    fn hertz(&self) -> Option<Hertz> {
        let grain = self.grain_material?;
        (self.model == LawName::HertzMindlin)
            .then(|| Hertz::new(&grain, &self.wall_material.unwrap_or(grain)))
    }

    /// The Rayleigh time of a Hertz–Mindlin job's smallest contact radius `r_min` (m) at
    /// density `rho`; `None` for the linear law.
    pub fn rayleigh_time(&self, r_min: f64, rho: f64) -> Option<f64> {
        let grain = self.grain_material?;
        (self.model == LawName::HertzMindlin).then(|| grain.rayleigh_time(r_min, rho))
    }

    /// The law's own fields: each read by one law only, so one set for the other is refused.
    fn validate_law(&self) -> Result<(), String> {
        let linear = Self::default();
        match self.model {
            LawName::Linear => {
                for (field, set) in [
                    ("grain_material", self.grain_material.is_some()),
                    ("wall_material", self.wall_material.is_some()),
                ] {
                    if set {
                        return Err(format!(
                            "contact.{field} is read by contact.model \"hertz-mindlin\" only; this job's law is \"linear\""
                        ));
                    }
                }
            }
            LawName::HertzMindlin => {
                let Some(grain) = &self.grain_material else {
                    return Err("contact.model \"hertz-mindlin\" needs contact.grain_material: {\"youngs_modulus\": Pa, \"poisson_ratio\": ...}".into());
                };
                grain.validate("contact.grain_material")?;
                if let Some(wall) = &self.wall_material {
                    wall.validate("contact.wall_material")?;
                }
                for (field, same) in [
                    ("kn", self.kn == linear.kn),
                    ("ks_over_kn", self.ks_over_kn == linear.ks_over_kn),
                ] {
                    if !same {
                        return Err(format!(
                            "contact.{field} is the linear law's; contact.model \"hertz-mindlin\" takes its springs from contact.grain_material and contact.wall_material: leave contact.{field} out"
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), String> {
        self.validate_law()?;
        let (kn_lo, kn_hi) = limits::KN;
        if !(self.kn.is_finite() && self.kn >= kn_lo && self.kn <= kn_hi) {
            return Err(format!(
                "contact.kn must lie in [{kn_lo:e}, {kn_hi:e}] N/m, got {:?}",
                self.kn
            ));
        }
        if !(self.ks_over_kn.is_finite() && self.ks_over_kn >= 0.0) {
            return Err(format!(
                "contact.ks_over_kn must be >= 0, got {}",
                self.ks_over_kn
            ));
        }
        for (name, d, lo, hi, what) in [
            (
                "phi_pp",
                &self.phi_pp,
                0.0,
                90.0,
                "friction angles in [0, 90) degrees",
            ),
            (
                "phi_pw",
                &self.phi_pw,
                0.0,
                90.0,
                "friction angles in [0, 90) degrees",
            ),
            ("e_n_pp", &self.e_n_pp, 0.0, 1.0, "restitution in (0, 1]"),
            ("e_n_pw", &self.e_n_pw, 0.0, 1.0, "restitution in (0, 1]"),
        ] {
            d.validate().map_err(|e| format!("contact.{name}: {e}"))?;
            let friction = name.starts_with("phi");
            let bad_lo = if friction {
                d.min() < lo
            } else {
                d.min() <= lo
            };
            let bad_hi = if friction {
                d.max() >= hi
            } else {
                d.max() > hi
            };
            if bad_lo || bad_hi {
                return Err(format!(
                    "contact.{name} must give {what}, its draws span [{}, {}]",
                    d.min(),
                    d.max()
                ));
            }
        }
        Ok(())
    }
}

/// One run. Key names are the ones the store, campaigns and reports use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    pub device: DeviceKind,
    #[serde(default)]
    pub model: Model,
    /// The grain (docs/physics.md#grains-as-data): a built-in's name or the grain itself;
    /// left out for the model's own grain (`jgs-tetra`, `jgs-tetra-pp`), so older jobs keep
    /// their keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grain: Option<GrainSpec>,
    /// The size distribution (docs/physics.md#size-distributions): classes of the grain (or
    /// of other grains) with mass or number fractions, or a continuous law cut into
    /// classes; left out for one size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sizes: Option<SizeSpec>,
    /// Grains placed by the generation; default: the device's reference count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_part: Option<usize>,
    #[serde(default)]
    pub seed: u64,
    /// Grain density, kg/m^3 (physical: 1111; many series use 10,000 to allow a larger dt).
    #[serde(default = "default_rho")]
    pub rho: f64,
    #[serde(default)]
    pub wall_speed_factor: WallSpeedFactor,
    /// Absolute time step, s (exclusive with `dt_fraction`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Time step as a fraction of `t_ref = sqrt(m_min / K_n)` (default 0.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_fraction: Option<f64>,
    /// Generation friction angle, degrees; default: the mean of `contact.phi_pp`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_gen: Option<f64>,
    /// Generation friction angle of the grain–wall contacts, degrees; default: `phi_gen`
    /// (left out of the job, and so of its key, while unset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_gen_wall: Option<f64>,
    #[serde(default)]
    pub contact: ContactSpec,
    #[serde(default)]
    pub geometry: Geometry,
    #[serde(default)]
    pub stop: StopRules,
    #[serde(default)]
    pub measure: MeasureSettings,
    /// Sleeping grains in the collapse and repose (off by default; left out of the job's
    /// JSON, and so of its key, while it is the default).
    #[serde(default, skip_serializing_if = "SleepSpec::is_default")]
    pub sleep: SleepSpec,
    /// The kernel's stability limits (left out of the job's JSON, and so of its key, while
    /// they hold their defaults).
    #[serde(default, skip_serializing_if = "StabilityChecks::is_default")]
    pub stability: StabilityChecks,
    /// How the potential particles' contacts are solved (model `"potential"` only; left out
    /// of the job's JSON, and so of its key, at its default `"newton"`).
    #[serde(default, skip_serializing_if = "PotentialSolver::is_default")]
    pub potential_solver: PotentialSolver,
}

/// A stored job's JSON with the blocks that are left out while they hold their defaults
/// (`sleep`, `measure.tetrahedra`, `stop.generation_damping_in_flight`, a potential-particle
/// job's `potential_solver`: left out so that older jobs keep their keys) put back,
/// so that reports and charts can select on them (`sleep.enabled=false`).
pub fn with_defaults_shown(mut job: serde_json::Value) -> serde_json::Value {
    if let Some(o) = job.as_object_mut() {
        o.entry("sleep")
            .or_insert_with(|| serde_json::to_value(SleepSpec::default()).expect("plain data"));
        o.entry("stability").or_insert_with(|| {
            serde_json::to_value(StabilityChecks::default()).expect("plain data")
        });
        if let Some(m) = o.get_mut("measure").and_then(|m| m.as_object_mut()) {
            m.entry("tetrahedra")
                .or_insert(serde_json::Value::Bool(true));
        }
        if let Some(s) = o.get_mut("stop").and_then(|s| s.as_object_mut()) {
            s.entry("generation_damping_in_flight")
                .or_insert(serde_json::Value::Bool(true));
        }
        if let Some(c) = o.get_mut("contact").and_then(|c| c.as_object_mut()) {
            c.entry("model")
                .or_insert(serde_json::Value::from(LawName::Linear.name()));
        }
        if o.get("model").and_then(|m| m.as_str()) == Some(Model::Potential.name()) {
            o.entry("potential_solver").or_insert_with(|| {
                serde_json::to_value(PotentialSolver::default()).expect("plain data")
            });
        }
    }
    job
}

fn default_rho() -> f64 {
    1111.0
}

pub const DEFAULT_DT_FRACTION: f64 = 0.3;

/// Bounds that catch a typo before anything runs: each is far beyond what the study or
/// any laboratory grain needs, and below where the run would exhaust memory or never end.
pub mod limits {
    /// Grains in one run: 1,000,000 grains of 4 spheres take about 3 GB in the kernel
    /// (about 700 B a sphere) and as much again in the measurements; the study's largest
    /// sample has 50,000.
    pub const MAX_GRAINS: usize = 1_000_000;
    /// Grain density, kg/m^3 (the study: 100 to 10,000; osmium: 22,600).
    pub const RHO: (f64, f64) = (1.0, 1e6);
    /// Contact stiffness `K_n`, N/m (the study: 1,200 and 58,250).
    pub const KN: (f64, f64) = (1e-3, 1e12);
    /// Any container length, m: the surface grid has `(L / d_clump)^2` cells, 10^6 at 10 m.
    pub const MAX_LENGTH_M: f64 = 10.0;
    /// Steps a run may need at most (generation, the wall's travel and the repose at their
    /// time limits): 10^9 is about a year of one core at the reference size.
    pub const MAX_STEPS: f64 = 1e9;
}

/// Above this factor the axisymmetric AOR drops (docs/physics.md#devices): warned, not
/// refused.
pub const AXISYMMETRIC_FACTOR_LIMIT: f64 = 10.0;

impl Job {
    /// A job with every default for `device`.
    pub fn new(device: DeviceKind) -> Self {
        Self {
            device,
            model: Model::Clump,
            grain: None,
            sizes: None,
            n_part: None,
            seed: 0,
            rho: default_rho(),
            wall_speed_factor: WallSpeedFactor::default(),
            dt: None,
            dt_fraction: None,
            phi_gen: None,
            phi_gen_wall: None,
            contact: ContactSpec::default(),
            geometry: Geometry::default(),
            stop: StopRules::default(),
            measure: MeasureSettings::default(),
            sleep: SleepSpec::default(),
            stability: StabilityChecks::default(),
            potential_solver: PotentialSolver::default(),
        }
    }

    /// Parses a job from JSON; the error names the bad key.
    pub fn from_json(text: &str) -> Result<Self, String> {
        if let Some(path) = crate::json_keys::first_duplicate(text) {
            return Err(format!(
                "invalid job: {path}: {}",
                crate::json_keys::duplicate_message(&path)
            ));
        }
        serde_json::from_str(text).map_err(|e| format!("invalid job: {e}"))
    }

    /// Parses a job file's text, reading the grain files it names (its own grain, a size
    /// class's) from `folder` (the job file's own) into the job.
    pub fn from_json_beside(text: &str, folder: &std::path::Path) -> Result<Self, String> {
        let mut job = Self::from_json(text);
        if job.is_err()
            && let Ok(mut v) = serde_json::from_str::<serde_json::Value>(text)
        {
            let before = v.clone();
            crate::scene::grain::inline_grain_file(&mut v, folder)?;
            if v != before {
                job = serde_json::from_value(v).map_err(|e| format!("invalid job: {e}"));
            }
        }
        job
    }

    /// The time step of a filled job and its reference time, s: `t_ref = sqrt(m_min / K_n)`
    /// (`m_min`: the lightest size class's grain) for the linear law; for Hertz–Mindlin the
    /// shortest Hertz impact of that grain at the scene's free-fall speed over pi, which is
    /// what `sqrt(m / K_n)` is to a linear spring's impact (docs/physics.md#time-step).
    pub fn time_step(&self) -> (f64, f64) {
        let mix = self.mix();
        let m_min = self.rho * mix.lightest_volume();
        let t_ref = match self.contact.model().hertz {
            None => (m_min / self.contact.kn).sqrt(),
            Some(h) => {
                let v = crate::scene::free_fall_speed(&mix, &self.device_geometry(), self.n_part());
                h.shortest_contact(m_min, self.smallest_contact_radius(), v) / std::f64::consts::PI
            }
        };
        let dt = self
            .dt
            .unwrap_or_else(|| self.dt_fraction.expect("filled job") * t_ref);
        (dt, t_ref)
    }

    /// The smallest contact radius of the job's grains, m.
    pub fn smallest_contact_radius(&self) -> f64 {
        (self.mix().classes().iter())
            .map(|c| c.grain.contact_radius())
            .fold(f64::INFINITY, f64::min)
    }

    /// The scene's free-fall overlap ([`crate::scene::free_fall_overlap`]): a fall through
    /// the generation container, which is the longest fall of both phases.
    pub fn free_fall_overlap(&self) -> f64 {
        crate::scene::free_fall_overlap(
            &self.mix(),
            self.rho,
            &self.contact.model(),
            &self.device_geometry(),
            self.n_part(),
        )
    }

    /// The run's overlap limit, as a fraction of the smaller radius.
    pub fn overlap_limit(&self) -> f64 {
        self.stability.overlap_limit(self.free_fall_overlap())
    }

    /// The job's grain, resolved (of a filled job: always valid).
    pub fn grain(&self) -> Grain {
        Grain::resolve(self.grain.as_ref(), self.model).expect("a filled job's grain resolves")
    }

    /// The job's size classes: its grain alone, or the classes of `sizes` (of a filled job:
    /// always valid).
    pub fn mix(&self) -> GrainMix {
        self.mix_checked().expect("a filled job's sizes resolve")
    }

    pub(crate) fn mix_checked(&self) -> Result<GrainMix, String> {
        let grain = Grain::resolve(self.grain.as_ref(), self.model)?;
        match &self.sizes {
            None => Ok(GrainMix::single(grain)),
            Some(s) => GrainMix::resolve(&grain, s, self.model),
        }
    }

    /// The resolved device lengths (of a filled job, its `geometry` as given).
    pub fn device_geometry(&self) -> DeviceGeometry {
        DeviceGeometry::resolve(self.device, self.n_part(), &self.geometry)
    }

    pub fn n_part(&self) -> usize {
        self.n_part.unwrap_or(self.device.reference_count())
    }

    /// The moving wall's release: its speed in m/s, or instant.
    pub fn release(&self) -> Release {
        match self.wall_speed_factor {
            WallSpeedFactor::Factor(f) => Release::Speed(f * self.device.reference_wall_speed()),
            WallSpeedFactor::Instant => Release::Instant,
        }
    }
}
