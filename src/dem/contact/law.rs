//! The contact laws (docs/physics.md#contact-law): what a contact's springs and dashpots are
//! at its overlap. The linear law's are the same for every contact ([`Stiffness`]);
//! Hertz–Mindlin's grow with the square root of the overlap times the contact's effective
//! radius ([`Hertz`]). The contact passes are compiled once per law, so the linear law's
//! step reads nothing of the other.

use super::hertz::Hertz;
use super::linear::Stiffness;

/// A contact's springs (N/m) and dashpots (N s/m) at one overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Local {
    pub kn: f64,
    pub kt: f64,
    pub cn: f64,
    /// The tangential dashpot, acting while the contact sticks (zero in the linear law).
    pub ct: f64,
}

/// A contact law, as the state's evaluation reads it.
pub trait Law: Copy + Send + Sync {
    /// The springs and dashpots of a contact at overlap `un` (m) whose drawn damping is `cn`,
    /// its effective radius `r_eff` (m); `wall` for a wall contact.
    fn local(&self, wall: bool, cn: f64, un: f64, r_eff: f64) -> Local;

    /// Whether the law has a tangential dashpot.
    fn damps_tangent(&self) -> bool;

    /// The normal spring's energy over `k_n u_n^2`, `k_n` its stiffness at `u_n`: 1/2 for a
    /// linear spring, 2/5 for Hertz's (`F = K u^{3/2}` stores `2/5 F u`).
    fn normal_energy_factor(&self) -> f64;
}

impl Law for Stiffness {
    #[inline(always)]
    fn local(&self, _wall: bool, cn: f64, _un: f64, _r_eff: f64) -> Local {
        Local {
            kn: self.kn,
            kt: self.kt,
            cn,
            ct: 0.0,
        }
    }

    #[inline(always)]
    fn damps_tangent(&self) -> bool {
        false
    }

    #[inline(always)]
    fn normal_energy_factor(&self) -> f64 {
        0.5
    }
}

/// The law of a run, chosen by its contact model (`contact.model`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactLaw {
    Linear(Stiffness),
    HertzMindlin(Hertz),
}

impl Law for ContactLaw {
    #[inline]
    fn local(&self, wall: bool, cn: f64, un: f64, r_eff: f64) -> Local {
        match self {
            Self::Linear(k) => k.local(wall, cn, un, r_eff),
            Self::HertzMindlin(h) => h.local(wall, cn, un, r_eff),
        }
    }

    fn damps_tangent(&self) -> bool {
        matches!(self, Self::HertzMindlin(_))
    }

    fn normal_energy_factor(&self) -> f64 {
        match self {
            Self::Linear(k) => k.normal_energy_factor(),
            Self::HertzMindlin(h) => h.normal_energy_factor(),
        }
    }
}

/// Runs `$body` with `$law` bound to the run's law as its own type, so that each law's pass
/// is compiled on its own.
macro_rules! with_law {
    ($contact_law:expr, $law:ident => $body:expr) => {
        match $contact_law {
            $crate::dem::contact::law::ContactLaw::Linear($law) => $body,
            $crate::dem::contact::law::ContactLaw::HertzMindlin($law) => $body,
        }
    };
}
pub(crate) use with_law;

/// The effective radius of two spheres in contact, `r_a r_b / (r_a + r_b)`.
#[inline(always)]
pub fn effective_radius(r_a: f64, r_b: f64) -> f64 {
    r_a * r_b / (r_a + r_b)
}
