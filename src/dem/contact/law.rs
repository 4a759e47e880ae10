//! The one contact law every kind of pair goes through (docs/physics.md#contact-law): the
//! contact's properties drawn at first touch, the relative velocity at the contact point
//! from the partners' rigid motion, the spring-dashpot-slider of `contact_law`, and the
//! output the gather reads.

use super::ContactOut;
use super::geometry::ContactGeometry;
use crate::dem::bodies::Bodies;
use crate::dem::contact_law::{ContactState, Dissipation, Stiffness};
use crate::dem::params::Params;
use nalgebra::Vector3;

/// A body's rigid motion: its centre, velocity and angular velocity.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Motion {
    pub center: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub spin: Vector3<f64>,
}

impl Motion {
    #[inline]
    pub fn of(b: &Bodies, k: usize) -> Self {
        Self {
            center: b.position[k],
            velocity: b.velocity[k],
            spin: b.angular_velocity[k],
        }
    }

    /// Velocity of the body's material point at `p`.
    #[inline]
    fn at(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.spin.cross(&(p - self.center))
    }
}

/// Draws the contact's friction and damping at its first touch, from the run's seed and the
/// contact's identity (`m_eff`, the effective mass the damping is scaled by, is asked for
/// only then).
#[inline]
pub(crate) fn draw_once(
    state: &mut ContactState,
    p: &Params,
    identity: u64,
    wall: bool,
    m_eff: impl FnOnce() -> f64,
) {
    if !state.has_props() {
        state.props = p.contact.draw(p.seed, identity, wall, m_eff());
    }
}

/// The law between two bodies: the force on `b` (at the geometry's point) and what the law
/// dissipated.
#[inline]
pub(crate) fn between_bodies(
    state: &mut ContactState,
    springs: Stiffness,
    g: &ContactGeometry,
    a: &Motion,
    b: &Motion,
    dt: f64,
) -> (ContactOut, Dissipation) {
    let (va, vb) = (a.at(&g.point), b.at(&g.point));
    let spin = 0.5 * (a.spin + b.spin).dot(&g.normal);
    respond(state, springs, g, vb - va, spin, dt)
}

/// The law between a wall moving at `wall_velocity` (without spin) and a body: the force
/// on the body and what the law dissipated.
#[inline]
pub(crate) fn against_wall(
    state: &mut ContactState,
    springs: Stiffness,
    g: &ContactGeometry,
    body: &Motion,
    wall_velocity: &Vector3<f64>,
    dt: f64,
) -> (ContactOut, Dissipation) {
    let v = body.at(&g.point);
    let spin = body.spin.dot(&g.normal) * 0.5;
    respond(state, springs, g, v - wall_velocity, spin, dt)
}

/// The spring-dashpot-slider at the contact, given the second partner's velocity relative
/// to the first's and the spin about the normal.
#[inline]
fn respond(
    state: &mut ContactState,
    springs: Stiffness,
    g: &ContactGeometry,
    relative_velocity: Vector3<f64>,
    spin: f64,
    dt: f64,
) -> (ContactOut, Dissipation) {
    let law = state.evaluate(springs, g.normal, g.overlap, relative_velocity, spin, dt);
    let out = ContactOut {
        force: law.force,
        point: g.point,
    };
    (out, law.dissipated)
}

/// Effective mass of two bodies.
#[inline]
pub(crate) fn effective_mass(b: &Bodies, i: usize, j: usize) -> f64 {
    b.mass[i] * b.mass[j] / (b.mass[i] + b.mass[j])
}
