//! Contact materials and the per-contact draw of friction and restitution
//! (docs/physics.md#contact-properties): each contact's values come from a random stream
//! that depends only on the run seed and the contact's identity, so any thread count gives
//! the same values and a pair that separates and touches again gets the same ones.

use super::distribution::Distribution;
use super::hertz::Hertz;
use super::law::ContactLaw;
use super::linear::{ContactProps, DampingRecipe, Stiffness, damping_for_restitution};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// Friction angle (degrees) and normal restitution of one kind of surface pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfacePair {
    pub friction_deg: Distribution,
    pub restitution: Distribution,
}

/// Everything that decides a contact's properties.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactModel {
    /// Normal stiffness of one contact, N/m.
    pub kn: f64,
    pub ks_over_kn: f64,
    pub damping: DampingRecipe,
    pub particle_particle: SurfacePair,
    pub particle_wall: SurfacePair,
    /// Hertz–Mindlin's moduli; `None` for the linear law (`kn`, `ks_over_kn`, `damping`).
    pub hertz: Option<Hertz>,
    /// When set (sample generation, `phi_gen`), every contact takes this friction angle (degrees).
    pub friction_override_deg: Option<f64>,
    /// When set (sample generation, `phi_gen_wall`), wall contacts take this friction angle
    /// instead of `friction_override_deg` (degrees).
    pub wall_friction_override_deg: Option<f64>,
}

impl ContactModel {
    /// The study's default "measured" set (docs/physics.md#contact-properties), until measured
    /// histograms replace it.
    pub fn study_default() -> Self {
        Self {
            kn: 58_250.0,
            ks_over_kn: 0.37,
            damping: DampingRecipe::Exact,
            particle_particle: SurfacePair {
                friction_deg: Distribution::normal(35.5, 2.0, 2.0),
                restitution: Distribution::normal(0.8, 0.05, 2.0),
            },
            particle_wall: SurfacePair {
                friction_deg: Distribution::normal(27.2, 2.0, 2.0),
                restitution: Distribution::normal(0.8, 0.05, 2.0),
            },
            hertz: None,
            friction_override_deg: None,
            wall_friction_override_deg: None,
        }
    }

    /// Fixed friction and restitution for both surface pairs.
    pub fn fixed(kn: f64, ks_over_kn: f64, phi_pp: f64, phi_pw: f64, e_n: f64) -> Self {
        Self {
            kn,
            ks_over_kn,
            damping: DampingRecipe::Exact,
            particle_particle: SurfacePair {
                friction_deg: Distribution::Fixed(phi_pp),
                restitution: Distribution::Fixed(e_n),
            },
            particle_wall: SurfacePair {
                friction_deg: Distribution::Fixed(phi_pw),
                restitution: Distribution::Fixed(e_n),
            },
            hertz: None,
            friction_override_deg: None,
            wall_friction_override_deg: None,
        }
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.kn.is_finite() && self.kn > 0.0) {
            return Err(format!("kn must be positive, got {}", self.kn));
        }
        if !(self.ks_over_kn.is_finite() && self.ks_over_kn >= 0.0) {
            return Err(format!("ks_over_kn must be >= 0, got {}", self.ks_over_kn));
        }
        for (name, pair) in [
            ("particle-particle", &self.particle_particle),
            ("particle-wall", &self.particle_wall),
        ] {
            pair.friction_deg
                .validate()
                .map_err(|e| format!("{name} friction: {e}"))?;
            pair.restitution
                .validate()
                .map_err(|e| format!("{name} restitution: {e}"))?;
            if pair.friction_deg.min() < 0.0 || pair.friction_deg.max() >= 90.0 {
                return Err(format!(
                    "{name} friction angles must lie in [0, 90) degrees, the distribution spans [{}, {}]",
                    pair.friction_deg.min(),
                    pair.friction_deg.max()
                ));
            }
            if pair.restitution.min() <= 0.0 || pair.restitution.max() > 1.0 {
                return Err(format!(
                    "{name} restitution must lie in (0, 1], the distribution spans [{}, {}]",
                    pair.restitution.min(),
                    pair.restitution.max()
                ));
            }
        }
        Ok(())
    }

    /// The spring constants every contact shares.
    pub fn stiffness(&self) -> Stiffness {
        Stiffness {
            kn: self.kn,
            kt: self.kn * self.ks_over_kn,
        }
    }

    /// The law every contact follows.
    pub fn law(&self) -> ContactLaw {
        match self.hertz {
            None => ContactLaw::Linear(self.stiffness()),
            Some(h) => ContactLaw::HertzMindlin(h),
        }
    }

    /// The friction coefficient and restitution of the contact `identity` (see
    /// [`pair_identity`] and [`wall_identity`]): the same for either law.
    pub fn drawn(&self, seed: u64, identity: u64, wall: bool) -> Drawn {
        let mut rng =
            rand_chacha::ChaCha8Rng::seed_from_u64(mix(seed ^ 0x05ee_dc04_7ac7, identity));
        let pair = if wall {
            &self.particle_wall
        } else {
            &self.particle_particle
        };
        let phi = pair.friction_deg.sample(&mut rng);
        let e = pair.restitution.sample(&mut rng).clamp(1e-9, 1.0);
        let over = if wall {
            self.wall_friction_override_deg
                .or(self.friction_override_deg)
        } else {
            self.friction_override_deg
        };
        let phi = over.unwrap_or(phi);
        Drawn {
            mu: phi.to_radians().tan(),
            restitution: e,
        }
    }

    /// Draws the properties of the contact `identity` whose reduced mass is `m_eff`: its
    /// friction, and its damping by the law.
    pub fn draw(&self, seed: u64, identity: u64, wall: bool, m_eff: f64) -> ContactProps {
        let d = self.drawn(seed, identity, wall);
        let cn = match &self.hertz {
            None => {
                let b = damping_for_restitution(d.restitution, self.damping);
                2.0 * b * (self.kn * m_eff).sqrt()
            }
            Some(h) => h.damping(wall, d.restitution, m_eff, self.damping),
        };
        ContactProps { cn, mu: d.mu }
    }
}

/// A contact's drawn values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drawn {
    /// Coulomb coefficient `tan(phi)`.
    pub mu: f64,
    pub restitution: f64,
}

/// A 64-bit identity of a sphere–sphere contact from the two spheres' stable keys
/// (body uid and member index), independent of their order.
pub fn pair_identity(key_a: u64, key_b: u64) -> u64 {
    let (lo, hi) = if key_a <= key_b {
        (key_a, key_b)
    } else {
        (key_b, key_a)
    };
    mix(mix(0x9a1e, lo), hi)
}

/// Identity of a sphere–wall contact.
pub fn wall_identity(sphere_key: u64, wall: u32) -> u64 {
    mix(mix(0x3a11, sphere_key), wall as u64)
}

/// SplitMix64-style mixing of two words: a cheap, well-spread hash for seeding.
fn mix(a: u64, b: u64) -> u64 {
    let mut z = a
        .wrapping_add(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(b.wrapping_mul(0xbf58_476d_1ce4_e5b9));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
