//! The kinetic energy the stopping rules watch.

use crate::dem::Bodies;

/// Kinetic energy of the bodies (translation and rotation), J: a cheap sum, fine to take
/// every step for the peak.
pub fn kinetic_energy(b: &Bodies) -> f64 {
    kinetic_energy_of(b, |_| true)
}

/// Kinetic energy of the bodies `k` with `keep(k)`, J.
pub fn kinetic_energy_of(b: &Bodies, keep: impl Fn(usize) -> bool) -> f64 {
    (0..b.len())
        .filter(|&k| keep(k))
        .map(|k| {
            0.5 * b.mass[k] * b.velocity[k].norm_squared()
                + 0.5 * b.angular_velocity[k].dot(&b.angular_momentum[k])
        })
        .sum()
}
