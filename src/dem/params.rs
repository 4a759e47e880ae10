//! Every numerical knob of the kernel: the time step, gravity, the contact model and its
//! seed, damping, the broad phase's skin and the stability limits. A world changes them only
//! through its setters, which keep its energy books and sleeping bodies consistent.

use super::contact::material::ContactModel;
use nalgebra::Vector3;

/// Every numerical knob of the kernel, in one place.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Time step, s.
    pub dt: f64,
    pub gravity: Vector3<f64>,
    pub contact: ContactModel,
    /// Seed of the per-contact property draws.
    pub seed: u64,
    /// Cundall's non-viscous local damping coefficient (0 switches it off).
    pub local_damping: f64,
    /// Whether the local damping also acts on a body that touches nothing, where it lowers
    /// gravity's net pull to `(1 - local_damping) g`; `false` damps only bodies in contact.
    pub damp_in_flight: bool,
    /// Verlet skin as a fraction of the smallest member radius.
    pub skin_fraction: f64,
    /// An overlap beyond this fraction of the smaller radius stops the run as unstable.
    pub max_overlap_fraction: f64,
    /// Steps between the energy-balance stability checks.
    pub check_interval: u64,
    /// Energy gained beyond the balance, as a fraction of the energy scale (dissipated plus
    /// peak mechanical), that stops the run as unstable.
    pub energy_growth_tolerance: f64,
    /// Sleeping bodies (`None`: every body is integrated every step); see `world::sleep`.
    pub sleep: Option<SleepRule>,
    /// How potential particles' warm-started contacts are solved (nothing for clumps).
    pub potential_solver: crate::dem::potential::Solver,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            dt: 1e-5,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            contact: ContactModel::study_default(),
            seed: 0,
            local_damping: 0.0,
            damp_in_flight: true,
            skin_fraction: 0.3,
            max_overlap_fraction: 0.3,
            check_interval: 100,
            energy_growth_tolerance: 0.1,
            sleep: None,
            potential_solver: Default::default(),
        }
    }
}

/// Sleeping bodies (`world::sleep`): the switch and its two thresholds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepRule {
    /// A body is calm while `v^2 + omega.L / m` (twice its kinetic energy per unit mass)
    /// stays below `speed^2`, m/s.
    pub speed: f64,
    /// Steps a body, and every body it touches, must have been calm before it may sleep.
    pub calm_steps: u32,
}

impl SleepRule {
    /// Whether a body moving at `v` wakes a sleeping body it touches: above
    /// [`WAKE_SPEED_FACTOR`] times the calm speed (a margin, so that grains creeping about
    /// the calm speed do not wake and put their neighbours to sleep over and over).
    #[inline]
    pub fn wakes(&self, v: &nalgebra::Vector3<f64>) -> bool {
        v.norm_squared() > (WAKE_SPEED_FACTOR * self.speed).powi(2)
    }
}

/// The wake speed over the calm speed.
pub const WAKE_SPEED_FACTOR: f64 = 3.0;

/// Whether a body of mass `m` with velocity `v`, angular velocity `w` and angular
/// momentum `l` is calm by `rule`.
#[inline]
pub fn is_calm(
    rule: &SleepRule,
    v: &nalgebra::Vector3<f64>,
    w: &nalgebra::Vector3<f64>,
    l: &nalgebra::Vector3<f64>,
    m: f64,
) -> bool {
    v.norm_squared() + w.dot(l) / m < rule.speed * rule.speed
}
