//! The kernel's two stability checks, as a job sets them (the job's `stability` block,
//! docs/physics.md#unstable-runs): an overlap limit, checked every step, and an
//! energy-balance limit, checked every `check_interval` steps. Either stops a run as
//! `unstable`.
//!
//! The overlap limit follows the contact's stiffness: an overlap is a sign of a failing
//! integration only beyond what the softest physical event of the scene makes, a grain
//! landing head-on on a wall after a free fall through the whole generation container
//! ([`free_fall_overlap`]). Stiff contacts stay under `max_overlap_fraction` there; soft ones
//! may overlap more, and their limit rises to that bound.

use super::device::DeviceGeometry;
use super::grain::Grain;
use super::sizes::GrainMix;
use crate::dem::{ContactModel, Params};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StabilityChecks {
    /// The overlap limit, as a fraction of the smaller radius; with the `free-fall` rule the
    /// least the limit may be.
    pub max_overlap_fraction: f64,
    /// Energy gained beyond the balance, as a fraction of the energy scale (peak mechanical
    /// energy, dissipated energy and the walls' work), that stops the run; `null` leaves the
    /// overlap limit alone.
    pub energy_growth_tolerance: Option<f64>,
    /// How the overlap limit is set (left out of the job, and so of its key, at its
    /// default).
    #[serde(skip_serializing_if = "OverlapRule::is_default")]
    pub overlap_rule: OverlapRule,
}

/// How a run's overlap limit is set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OverlapRule {
    /// The larger of `max_overlap_fraction` and the scene's free-fall overlap, at most 1.
    #[default]
    FreeFall,
    /// `max_overlap_fraction` alone, whatever the stiffness.
    Fixed,
}

impl OverlapRule {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl Default for StabilityChecks {
    fn default() -> Self {
        let p = Params::default();
        Self {
            max_overlap_fraction: p.max_overlap_fraction,
            energy_growth_tolerance: Some(p.energy_growth_tolerance),
            overlap_rule: OverlapRule::default(),
        }
    }
}

/// The scene's free-fall overlap: [`impact_overlap`] after a fall through the whole
/// generation container of `geometry` for `n_part` grains, the longest fall of both phases.
/// With several size classes the heaviest grain may land on the smallest one resting on the
/// floor, and press its contact with its whole mass: the mass is the heaviest class's, the
/// radius the smallest contact radius of any class (with one size, the grain's own).
pub fn free_fall_overlap(
    mix: &GrainMix,
    rho: f64,
    contact: &ContactModel,
    geometry: &DeviceGeometry,
    n_part: usize,
) -> f64 {
    let speed = free_fall_speed(mix, geometry, n_part);
    let classes = mix.classes().iter().map(|c| &c.grain);
    let heaviest = classes.clone().map(Grain::volume).fold(0.0, f64::max);
    let smallest = classes
        .map(Grain::contact_radius)
        .fold(f64::INFINITY, f64::min);
    let mass = rho * heaviest;
    match &contact.hertz {
        None => impact_overlap(mass, smallest, contact.kn, speed),
        Some(h) => hertz_impact_overlap(mass, smallest, h.wall.e_star, speed),
    }
}

/// The speed of a fall through the generation container (m/s), the longest fall of both
/// phases: the fastest impact of a scene.
pub fn free_fall_speed(mix: &GrainMix, geometry: &DeviceGeometry, n_part: usize) -> f64 {
    let height = super::generation_height(geometry, mix, n_part);
    (2.0 * Params::default().gravity.norm() * height).sqrt()
}

/// The largest overlap a grain of mass `mass` (kg) makes on a contact of normal stiffness
/// `kn` (N/m) when it lands on a wall at `speed` (m/s, `sqrt(2 g height)` after its fall),
/// as a fraction of the contact radius `radius` (m): the undamped spring's
/// `v sqrt(m / K_n)`. A wall contact has the grain's whole mass as its reduced mass, the
/// most any contact of the scene has; the moving walls slide along their faces, so they add
/// no approach speed.
fn impact_overlap(mass: f64, radius: f64, kn: f64, speed: f64) -> f64 {
    speed * (mass / kn).sqrt() / radius
}

/// As [`impact_overlap`] for a Hertz contact of effective modulus `e_star` (Pa) and
/// effective radius `radius`: `(15 m v^2 / (16 E* sqrt(R)))^{2/5}` (the undamped Hertz
/// impact's largest overlap) over `radius`.
fn hertz_impact_overlap(mass: f64, radius: f64, e_star: f64, speed: f64) -> f64 {
    (15.0 * mass * speed * speed / (16.0 * e_star * radius.sqrt())).powf(0.4) / radius
}

impl StabilityChecks {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks every value; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let o = self.max_overlap_fraction;
        if !(o > 0.0 && o <= 1.0) {
            return Err(format!(
                "stability.max_overlap_fraction must lie in (0, 1], got {o}"
            ));
        }
        if let Some(t) = self.energy_growth_tolerance
            && !(t.is_finite() && t > 0.0)
        {
            return Err(format!(
                "stability.energy_growth_tolerance must be a positive number or null, got {t}"
            ));
        }
        Ok(())
    }

    /// The overlap limit of a scene whose free-fall overlap is `free_fall` (see
    /// [`free_fall_overlap`]).
    pub fn overlap_limit(&self, free_fall: f64) -> f64 {
        match self.overlap_rule {
            OverlapRule::Fixed => self.max_overlap_fraction,
            OverlapRule::FreeFall => self.max_overlap_fraction.max(free_fall.min(1.0)),
        }
    }

    /// Sets the kernel's limits for a scene whose free-fall overlap is `free_fall`.
    pub fn apply(&self, params: &mut Params, free_fall: f64) {
        params.max_overlap_fraction = self.overlap_limit(free_fall);
        params.energy_growth_tolerance = self.energy_growth_tolerance.unwrap_or(f64::INFINITY);
        if self.overlap_rule == OverlapRule::FreeFall && free_fall > 1.0 {
            tracing::warn!(
                "a free fall through the container overlaps {free_fall:.2} of the contact radius \
                 at this stiffness: the overlap limit stays at 1 (contact.kn too low for the scene, \
                 or size classes far apart?)"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_fall_overlap_is_the_undamped_springs_amplitude() {
        // The study's grain at 1111 kg/m^3 (3.700e-4 kg) on a 1.2 kN/m spring after 0.57 m:
        // v = 3.344 m/s, sqrt(m / K_n) = 5.553e-4 s, 1.857e-3 m = 0.599 of the member radius
        // 3.101e-3 m (hand values, to their 4 digits).
        let clump = Grain::default_of(crate::scene::Model::Clump);
        let (m, r) = (1111.0 * clump.volume(), clump.contact_radius());
        let f = impact_overlap(m, r, 1200.0, (2.0 * 9.81 * 0.57f64).sqrt());
        assert!((f - 0.599).abs() < 1e-3, "{f}");
        // Four times the stiffness halves it; four times the height doubles it.
        let stiff = impact_overlap(m, r, 4800.0, (2.0 * 9.81 * 0.57f64).sqrt());
        let tall = impact_overlap(m, r, 1200.0, (2.0 * 9.81 * 4.0 * 0.57f64).sqrt());
        assert!((stiff / f - 0.5).abs() < 1e-12 && (tall / f - 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_limit_rises_only_for_soft_contacts_and_never_past_one() {
        let rule = StabilityChecks::default();
        assert_eq!(rule.overlap_limit(0.1), 0.3);
        assert_eq!(rule.overlap_limit(0.6), 0.6);
        assert_eq!(rule.overlap_limit(3.0), 1.0);
        let fixed = StabilityChecks {
            overlap_rule: OverlapRule::Fixed,
            ..StabilityChecks::default()
        };
        assert_eq!(fixed.overlap_limit(0.6), 0.3);
    }

    #[test]
    fn the_rule_stays_out_of_the_json_at_its_default() {
        let relaxed = StabilityChecks {
            energy_growth_tolerance: None,
            ..StabilityChecks::default()
        };
        let text = serde_json::to_string(&relaxed).unwrap();
        assert_eq!(
            text,
            r#"{"max_overlap_fraction":0.3,"energy_growth_tolerance":null}"#
        );
        let fixed: StabilityChecks = serde_json::from_str(r#"{"overlap_rule": "fixed"}"#).unwrap();
        assert_eq!(fixed.overlap_rule, OverlapRule::Fixed);
        let err = serde_json::from_str::<StabilityChecks>(r#"{"overlap_rule": "loose"}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("loose"), "{err}");
    }
}
