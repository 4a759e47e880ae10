//! The one evaluation every kind of touching contact goes through after its geometry
//! (docs/physics.md#contact-law): the contact's properties drawn at first touch, the
//! relative velocity at the contact point from the partners' rigid motion, the run's law
//! (`law`: linear or Hertz–Mindlin), the output the gather reads and the books of the pass.

use super::ContactOut;
use super::geometry::ContactGeometry;
use super::law::Law;
use crate::dem::bodies::Bodies;
use crate::dem::contact::linear::{ContactState, Dissipation};
use crate::dem::contact::material::{pair_identity, wall_identity};
use crate::dem::params::Params;
use nalgebra::Vector3;

/// A body's rigid motion: its centre, velocity and angular velocity.
#[derive(Clone, Copy, Debug)]
struct Motion {
    pub center: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub spin: Vector3<f64>,
}

impl Motion {
    #[inline]
    fn of(b: &Bodies, k: usize) -> Self {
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

/// Who touches in a contact, as the evaluation reads them.
#[derive(Clone, Copy)]
pub(crate) enum Partners<'a> {
    /// Two bodies; `b` takes the output's force as it is. The keys name the contact's
    /// chain (its draw): the stable keys of the two spheres or bodies.
    Bodies {
        a: usize,
        b: usize,
        key_a: u64,
        key_b: u64,
    },
    /// Body `body` (sphere or body key `key`) against wall `index` moving at `velocity`
    /// (without spin).
    Wall {
        body: usize,
        key: u64,
        index: u32,
        velocity: &'a Vector3<f64>,
    },
}

/// What one evaluation leaves for its pass.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Evaluated {
    /// Overlap over the radius the pass measures it by.
    pub ratio: f64,
    pub dissipated: Dissipation,
    /// Work the wall did on the body this step, J (zero for a pair).
    pub work: f64,
}

/// One touching contact after its geometry, whatever its kind: the properties drawn at
/// first touch from the run's seed and the contact's identity, both partners' motion, the
/// law, the output for the gather, and the books; `radius` is what the overlap ratio is
/// measured by, `r_eff` the contact's effective radius (read by laws whose springs depend on
/// it). Always inlined: a call per contact in the sphere pairs' loop costs a few
/// per cent of the step's instructions.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<L: Law>(
    p: &Params,
    b: &Bodies,
    law: &L,
    state: &mut ContactState,
    out: &mut ContactOut,
    g: &ContactGeometry,
    partners: Partners,
    radius: f64,
    r_eff: f64,
) -> Evaluated {
    let (o, dissipated, work) = match partners {
        Partners::Bodies {
            a,
            b: bb,
            key_a,
            key_b,
        } => {
            draw_once(state, p, pair_identity(key_a, key_b), false, || {
                effective_mass(b, a, bb)
            });
            let (ma, mb) = (Motion::of(b, a), Motion::of(b, bb));
            let (va, vb) = (ma.at(&g.point), mb.at(&g.point));
            let spin = 0.5 * (ma.spin + mb.spin).dot(&g.normal);
            let (o, d) = respond(state, law, false, r_eff, g, vb - va, spin, p.dt);
            (o, d, 0.0)
        }
        Partners::Wall {
            body,
            key,
            index,
            velocity,
        } => {
            draw_once(state, p, wall_identity(key, index), true, || b.mass[body]);
            let motion = Motion::of(b, body);
            let v = motion.at(&g.point);
            let spin = motion.spin.dot(&g.normal) * 0.5;
            let (o, d) = respond(state, law, true, r_eff, g, v - velocity, spin, p.dt);
            let work = o.force.dot(velocity) * p.dt;
            (o, d, work)
        }
    };
    *out = o;
    Evaluated {
        ratio: g.overlap / radius,
        dissipated,
        work,
    }
}

/// Draws the contact's friction and damping at its first touch, from the run's seed and the
/// contact's identity (`m_eff`, the effective mass the damping is scaled by, is asked for
/// only then).
#[inline]
fn draw_once(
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

/// The law at the contact, given the second partner's velocity relative to the first's and
/// the spin about the normal.
#[inline]
#[allow(clippy::too_many_arguments)]
fn respond<L: Law>(
    state: &mut ContactState,
    law: &L,
    wall: bool,
    r_eff: f64,
    g: &ContactGeometry,
    relative_velocity: Vector3<f64>,
    spin: f64,
    dt: f64,
) -> (ContactOut, Dissipation) {
    let out = state.evaluate(
        law,
        wall,
        r_eff,
        g.normal,
        g.overlap,
        relative_velocity,
        spin,
        dt,
    );
    let o = ContactOut {
        force: out.force,
        point: g.point,
    };
    (o, out.dissipated)
}

/// Effective mass of two bodies.
#[inline]
fn effective_mass(b: &Bodies, i: usize, j: usize) -> f64 {
    b.mass[i] * b.mass[j] / (b.mass[i] + b.mass[j])
}
