//! A sample's size classes (docs/physics.md#size-distributions): the job's grain alone, or
//! the classes of its `sizes` (a table or a cut continuous law), each a grain of its own
//! size with its mass and number fractions. The world has one template per class, largest
//! first; everything downstream that needs a grain size (the time step, the cloud, the
//! loss rules, the measurements) reads it from here.

pub mod law;
pub mod spec;

pub use spec::{Basis, ClassSpec, Size, SizeSpec};

use super::grain::{Grain, Model};
use crate::dem::{ClumpTemplate, Params, World};

/// Largest over smallest member-sphere radius a mix may have. The broad phase's cells are
/// as wide as the largest sphere's diameter and its Verlet skin is 0.3 of the smallest
/// radius, so a cell holds about `ratio^3` of the smallest spheres: at 10, a thousand, each
/// tested against every sphere of 27 cells at every rebuild.
pub const MAX_RADIUS_RATIO: f64 = 10.0;

/// One class: its grain at its size and its shares of the sample.
#[derive(Clone, Debug)]
pub struct SizeClass {
    pub grain: Grain,
    /// Factor on the grain the class was made from (1: its own size).
    pub scale: f64,
    pub mass_fraction: f64,
    pub number_fraction: f64,
}

/// The resolved classes of a job.
#[derive(Clone, Debug)]
pub struct GrainMix {
    /// Largest (by volume) first: template `k` of the world is class `k`.
    classes: Vec<SizeClass>,
    basis: Basis,
    /// How a continuous law was cut (none for a table or a single grain).
    discretisation: Option<String>,
    /// What was done to the table as given (normalised, classes left out).
    notes: Vec<String>,
}

impl GrainMix {
    /// The job's grain alone.
    pub fn single(grain: Grain) -> Self {
        Self {
            classes: vec![SizeClass {
                grain,
                scale: 1.0,
                mass_fraction: 1.0,
                number_fraction: 1.0,
            }],
            basis: Basis::Mass,
            discretisation: None,
            notes: Vec::new(),
        }
    }

    /// The classes of `spec` made from the job's `grain` (of `model`).
    pub fn resolve(grain: &Grain, spec: &SizeSpec, model: Model) -> Result<Self, String> {
        if model != Model::Clump {
            return Err(format!(
                "sizes: size distributions are built for clump grains; model \"{}\" takes one grain (leave sizes out)",
                model.name()
            ));
        }
        let d_ref = grain.volume_diameter();
        let mut discretisation = None;
        // (class grain, scale, weight in the basis, where it was given)
        let mut raw: Vec<(Grain, f64, f64, String)> = Vec::new();
        match spec {
            SizeSpec::Table { classes, .. } => {
                for (i, c) in classes.iter().enumerate() {
                    let at = format!("sizes.classes[{i}]");
                    let base = match &c.grain {
                        Some(g) => Grain::resolve(Some(g), model)
                            .map_err(|e| format!("{at}.grain: {e}"))?,
                        None => grain.clone(),
                    };
                    let scale = match c.size {
                        None => 1.0,
                        Some(Size::Scale(s)) => s,
                        Some(Size::Diameter(d)) => d / base.volume_diameter(),
                    };
                    raw.push((base, scale, c.fraction, at));
                }
            }
            SizeSpec::Law {
                law,
                diameters,
                min,
                max,
                bins,
                ..
            } => {
                let unit = if *diameters { "m" } else { "x the grain" };
                for (i, (size, w)) in law.classes(*min, *max, *bins)?.into_iter().enumerate() {
                    let scale = if *diameters { size / d_ref } else { size };
                    raw.push((grain.clone(), scale, w, format!("sizes class {i}")));
                }
                discretisation = Some(law.describe(*min, *max, *bins, unit));
            }
        }
        let mut notes = Vec::new();
        let given: f64 = raw.iter().map(|r| r.2).sum();
        if (given - 1.0).abs() > 1e-9 && matches!(spec, SizeSpec::Table { .. }) {
            notes.push(format!(
                "sizes: the {} fractions sum to {given}; each was divided by it",
                spec.basis().name()
            ));
        }
        let mut classes = Vec::new();
        for (base, scale, w, at) in raw {
            if w == 0.0 {
                notes.push(format!("{at} has no share and is left out"));
                continue;
            }
            let g = base.scaled(scale).map_err(|e| format!("{at}: {e}"))?;
            classes.push((g, scale, w / given));
        }
        // Largest first: the cloud places them first, where there is still room.
        classes.sort_by(|a, b| b.0.volume().total_cmp(&a.0.volume()));
        let by_number: Vec<f64> = match spec.basis() {
            Basis::Number => classes.iter().map(|c| c.2).collect(),
            Basis::Mass => classes.iter().map(|c| c.2 / c.0.volume()).collect(),
        };
        let by_mass: Vec<f64> = match spec.basis() {
            Basis::Mass => classes.iter().map(|c| c.2).collect(),
            Basis::Number => classes.iter().map(|c| c.2 * c.0.volume()).collect(),
        };
        let (sn, sm) = (by_number.iter().sum::<f64>(), by_mass.iter().sum::<f64>());
        let mix = Self {
            classes: classes
                .into_iter()
                .zip(by_number.iter().zip(&by_mass))
                .map(|((grain, scale, _), (n, m))| SizeClass {
                    grain,
                    scale,
                    mass_fraction: m / sm,
                    number_fraction: n / sn,
                })
                .collect(),
            basis: spec.basis(),
            discretisation,
            notes,
        };
        let ratio = mix.radius_ratio();
        if ratio > MAX_RADIUS_RATIO {
            return Err(format!(
                "sizes: the largest member sphere is {ratio:.3} times the smallest, above the {MAX_RADIUS_RATIO} the broad phase serves (its cells follow the largest sphere and its skin the smallest: a cell would hold about {:.0} of the smallest spheres)",
                ratio.powi(3)
            ));
        }
        Ok(mix)
    }

    pub fn classes(&self) -> &[SizeClass] {
        &self.classes
    }

    pub fn is_single(&self) -> bool {
        self.classes.len() == 1
    }

    pub fn basis(&self) -> Basis {
        self.basis
    }

    pub fn discretisation(&self) -> Option<&str> {
        self.discretisation.as_deref()
    }

    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// An empty world with one template per class.
    pub fn world(&self, params: Params) -> World {
        if self.is_single() {
            return self.classes[0].grain.world(params);
        }
        let templates: Vec<ClumpTemplate> = self
            .classes
            .iter()
            .map(|c| c.grain.template().clone())
            .collect();
        World::new(params, templates)
    }

    /// The smallest grain volume, m^3 (the lightest grain sets the time step).
    pub fn lightest_volume(&self) -> f64 {
        self.classes
            .iter()
            .map(|c| c.grain.volume())
            .fold(f64::INFINITY, f64::min)
    }

    /// The mean grain volume by number, m^3.
    pub fn mean_volume(&self) -> f64 {
        self.classes
            .iter()
            .map(|c| c.number_fraction * c.grain.volume())
            .sum()
    }

    /// Each class's circumscribed radius, by template.
    pub fn circumscribed_radii(&self) -> Vec<f64> {
        self.classes
            .iter()
            .map(|c| c.grain.circumscribed_radius())
            .collect()
    }

    pub fn largest_circumscribed_radius(&self) -> f64 {
        self.circumscribed_radii().into_iter().fold(0.0, f64::max)
    }

    pub fn smallest_circumscribed_radius(&self) -> f64 {
        self.circumscribed_radii()
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest over smallest volume-equivalent diameter.
    pub fn size_ratio(&self) -> f64 {
        let d: Vec<f64> = self
            .classes
            .iter()
            .map(|c| c.grain.volume_diameter())
            .collect();
        d.iter().copied().fold(0.0, f64::max) / d.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Largest over smallest member-sphere radius.
    fn radius_ratio(&self) -> f64 {
        let t = self.classes.iter().map(|c| c.grain.template());
        let hi = t.clone().map(|t| t.max_radius()).fold(0.0, f64::max);
        let lo = t.map(|t| t.min_radius()).fold(f64::INFINITY, f64::min);
        hi / lo
    }

    /// Grains of each class among `n`: `n` times the number fractions, rounded by the
    /// largest remainders (ties to the larger class), so that the counts sum to `n`.
    pub fn counts(&self, n: usize) -> Vec<usize> {
        let shares: Vec<f64> = self.classes.iter().map(|c| c.number_fraction).collect();
        crate::dem::quota::largest_remainder(n, &shares)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn mix(v: serde_json::Value) -> Result<GrainMix, String> {
        let spec = SizeSpec::from_value(&v)?;
        GrainMix::resolve(&Grain::default_of(Model::Clump), &spec, Model::Clump)
    }

    #[test]
    fn mass_fractions_become_number_fractions_by_the_class_volumes() {
        let m = mix(json!({"classes": [
            {"scale": 0.5, "fraction": 1},
            {"scale": 1.0, "fraction": 1}
        ]}))
        .unwrap();
        let c = m.classes();
        // Largest first; equal masses, so 8 small grains per large one.
        assert_eq!(c[0].scale, 1.0);
        assert!((c[0].mass_fraction - 0.5).abs() < 1e-12);
        assert!((c[1].number_fraction / c[0].number_fraction - 8.0).abs() < 1e-9);
        assert!(m.notes()[0].contains("sum to 2"), "{:?}", m.notes());
        assert!((m.size_ratio() - 2.0).abs() < 1e-12);
        let counts = m.counts(900);
        assert_eq!(counts, vec![100, 800]);
        assert_eq!(m.counts(10).iter().sum::<usize>(), 10);
    }

    #[test]
    fn a_diameter_names_the_sphere_of_the_grains_volume() {
        let g = Grain::default_of(Model::Clump);
        let d = g.volume_diameter();
        let m = mix(json!({"basis": "number", "classes": [{"diameter": d / 2.0, "fraction": 1}]}))
            .unwrap();
        assert!((m.classes()[0].scale - 0.5).abs() < 1e-12);
        assert!((m.lightest_volume() / g.volume() - 0.125).abs() < 1e-12);
    }

    #[test]
    fn bad_tables_are_refused_by_name() {
        for (v, says) in [
            (json!({"classes": []}), "at least one class"),
            (
                json!({"classes": [{"fraction": -0.1}]}),
                "sizes.classes[0].fraction must be >= 0",
            ),
            (
                json!({"classes": [{"fraction": 0}, {"fraction": 0}]}),
                "every fraction is 0",
            ),
            (
                json!({"classes": [{"scale": 0, "fraction": 1}]}),
                "sizes.classes[0].scale must be positive",
            ),
            (
                json!({"classes": [{"scale": 1, "diameter": 0.01, "fraction": 1}]}),
                "not both",
            ),
            (
                json!({"classes": [{"size": 1, "fraction": 1}]}),
                "unknown field \"size\"",
            ),
            (
                json!({"basis": "volume", "classes": [{"fraction": 1}]}),
                "sizes.basis",
            ),
            (
                json!({"classes": [{"scale": 1, "fraction": 1}, {"scale": 0.05, "fraction": 1}]}),
                "above the 10",
            ),
            (
                json!({"law": "log-normal", "median": 1, "sigma": 0.2, "min": 2, "max": 1, "bins": 4}),
                "must be above min",
            ),
            (
                json!({"law": "gamma", "min": 1, "max": 2, "bins": 4}),
                "sizes.law must be",
            ),
            (
                json!({"law": "log-normal", "median": 1, "sigma": 0.2, "min": 0.5, "max": 2, "bins": 0}),
                "sizes.bins",
            ),
            (
                json!({"law": "rosin-rammler", "d63": 1, "min": 0.5, "max": 2, "bins": 3}),
                "sizes.n is missing",
            ),
        ] {
            let e = mix(v.clone()).unwrap_err();
            assert!(e.contains(says), "{v}: {e}");
        }
        let spec = SizeSpec::from_value(&json!({"classes": [{"fraction": 1}]})).unwrap();
        let pp = Grain::default_of(Model::Potential);
        let e = GrainMix::resolve(&pp, &spec, Model::Potential).unwrap_err();
        assert!(e.contains("clump grains"), "{e}");
    }

    #[test]
    fn a_law_is_cut_into_classes_that_keep_its_weights() {
        let m = mix(json!({"law": "log-normal", "median": 1.0, "sigma": 0.3,
            "min": 0.6, "max": 1.6, "bins": 5}))
        .unwrap();
        assert_eq!(m.classes().len(), 5);
        let s: f64 = m.classes().iter().map(|c| c.mass_fraction).sum();
        assert!((s - 1.0).abs() < 1e-12);
        assert!(
            m.discretisation()
                .unwrap()
                .contains("5 classes equal in ln d")
        );
        assert!(m.notes().is_empty());
        let text = SizeSpec::from_value(&json!({"law": "log-normal", "median": 1.0, "sigma": 0.3,
            "min": 0.6, "max": 1.6, "bins": 5}))
        .unwrap()
        .to_value();
        assert_eq!(text["unit"], "scale");
        assert_eq!(SizeSpec::from_value(&text).unwrap().to_value(), text);
    }
}
