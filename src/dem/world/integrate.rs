//! The gather and the integration: each body sums its contact forces store by store in a
//! fixed order (`contact::gather`), adds gravity and Cundall's local damping, and advances
//! one leapfrog step; rotation exact about the angular momentum for isotropic grains, a
//! symmetric splitting for the others. Then the walls move.

use super::World;
use crate::dem::bodies::Bodies;
use crate::dem::contact::gather::gather;
use crate::dem::error::Unstable;
use crate::dem::params::{Params, is_calm};
use crate::dem::split::{BODY_PIECE, piece};
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

/// One body's state as the integration changes it.
struct BodyState<'a> {
    x: &'a mut Vector3<f64>,
    q: &'a mut UnitQuaternion<f64>,
    v: &'a mut Vector3<f64>,
    l: &'a mut Vector3<f64>,
    w: &'a mut Vector3<f64>,
    f_net: &'a mut Vector3<f64>,
    kin: &'a mut f64,
    diss: &'a mut f64,
    calm: &'a mut u32,
}

impl World {
    /// Gathers, integrates and books every awake body (a sleeping one asked to wake wakes
    /// first); fails on the first body whose state became non-finite.
    pub(super) fn integrate(&mut self) -> Result<(), Unstable> {
        let (bad, woken) = self.advance_bodies();
        self.sleep_stats.woken += woken;
        match bad {
            Some(k) => Err(self.unstable(format!(
                "non-finite state of body {} (uid {})",
                k, self.bodies.uid[k]
            ))),
            None => Ok(()),
        }
    }

    /// The walls move at their velocities.
    pub(super) fn move_walls(&mut self) {
        let dt = self.params.dt;
        for w in &mut self.walls {
            w.position += w.velocity * dt;
        }
    }

    /// Returns the first body whose state became non-finite, and how many sleeping bodies
    /// woke.
    fn advance_bodies(&mut self) -> (Option<usize>, u64) {
        let p = &self.params;
        let (pairs, walls) = (&self.pairs, &self.sphere_walls);
        let pm = self.potential.as_deref();
        let wake = &self.wake;
        let b = &mut self.bodies;
        let (mass, inertia) = (&b.mass, &b.inertia);
        (
            b.position.par_iter_mut(),
            b.orientation.par_iter_mut(),
            b.velocity.par_iter_mut(),
            b.angular_momentum.par_iter_mut(),
            b.angular_velocity.par_iter_mut(),
            b.force.par_iter_mut(),
            b.kinetic_at_step.par_iter_mut(),
            b.damping_dissipated.par_iter_mut(),
            b.asleep.par_iter_mut(),
            b.calm_steps.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(piece(BODY_PIECE))
            .map(|(k, (x, q, v, l, w, f_net, kin, diss, asleep, calm))| {
                let mut woke = 0u64;
                if *asleep {
                    if !wake.take(k) {
                        *kin = 0.0;
                        return (None, 0);
                    }
                    *asleep = false;
                    *calm = 1;
                    woke = 1;
                }
                let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
                gather(&pairs.by_body, pairs, k, x, &mut f, &mut t);
                gather(&walls.by_body, walls, k, x, &mut f, &mut t);
                if let Some(pm) = pm {
                    gather(&pm.pairs.by_body, &pm.pairs, k, x, &mut f, &mut t);
                    gather(&pm.walls.by_body, &pm.walls, k, x, &mut f, &mut t);
                }
                let body = BodyState {
                    x,
                    q,
                    v,
                    l,
                    w,
                    f_net,
                    kin,
                    diss,
                    calm,
                };
                let finite = advance(p, body, mass[k], &inertia[k], f, t);
                ((!finite).then_some(k), woke)
            })
            .reduce(
                || (None, 0),
                |a, b| (a.0.min(b.0).or(a.0).or(b.0), a.1 + b.1),
            )
    }
}

/// One leapfrog step of a body of mass `m` and principal moments `i` under the contact
/// force `f` and torque `t`: gravity, Cundall's damping, the new velocities, position and
/// orientation, the kinetic energy at the step and the calm count. Returns whether the state
/// is finite.
#[inline]
fn advance(
    p: &Params,
    s: BodyState,
    m: f64,
    i: &Vector3<f64>,
    mut f: Vector3<f64>,
    t: Vector3<f64>,
) -> bool {
    let (dt, lambda) = (p.dt, p.local_damping);
    let BodyState {
        x,
        q,
        v,
        l,
        w,
        f_net,
        kin,
        diss,
        calm,
    } = s;
    // Before gravity: a body with no contact force touches nothing.
    let damped =
        lambda > 0.0 && (p.damp_in_flight || f != Vector3::zeros() || t != Vector3::zeros());
    f += p.gravity * m;
    *f_net = f;
    let isotropic = i.x == i.y && i.y == i.z;
    // An isotropic body needs no frame change: omega = L / I.
    let omega = |q: &UnitQuaternion<f64>, l: &Vector3<f64>| {
        if isotropic {
            *l / i.x
        } else {
            Bodies::omega_of(q, i, l)
        }
    };
    let (v_old, w_old) = (*v, *w);
    if damped {
        // Cundall: -lambda |F| sign(v) per degree of freedom, v estimated at t.
        let v_t = *v + f * (0.5 * dt / m);
        let w_t = *w;
        let fd = damp(&f, &v_t, lambda);
        let td = damp(&t, &w_t, lambda);
        let v_new = *v + (f + fd) * (dt / m);
        let l_new = *l + (t + td) * dt;
        let w_new = omega(q, &l_new);
        *diss -= fd.dot(&(*v + v_new)) * 0.5 * dt + td.dot(&(*w + w_new)) * 0.5 * dt;
        *v = v_new;
        *l = l_new;
    } else {
        *v += f * (dt / m);
        *l += t * dt;
    }
    *x += *v * dt;
    *q = if isotropic {
        UnitQuaternion::from_scaled_axis(*l * (dt / i.x)) * *q
    } else {
        rotate_free(*q, l, i, dt)
    };
    *w = omega(q, l);
    *kin = 0.5 * m * v_old.dot(v) + 0.5 * w_old.dot(l);
    if let Some(rule) = &p.sleep {
        *calm = if is_calm(rule, v, w, l, m) {
            calm.saturating_add(1)
        } else {
            0
        };
    }
    x.iter()
        .chain(v.iter())
        .chain(w.iter())
        .all(|c| c.is_finite())
}

/// Cundall's damping force for a generalised force `f` and velocity `v`.
#[inline]
fn damp(f: &Vector3<f64>, v: &Vector3<f64>, lambda: f64) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        let s = if v[i] > 0.0 {
            1.0
        } else if v[i] < 0.0 {
            -1.0
        } else {
            0.0
        };
        -lambda * f[i].abs() * s
    })
}

/// Torque-free rotation of a body with distinct principal moments over `dt`: a symmetric
/// splitting into exact rotations about the principal axes (Dullweber, Leimkuhler &
/// McLachlan 1997), which keeps the world angular momentum exactly and the energy without drift.
fn rotate_free(
    q: UnitQuaternion<f64>,
    l: &Vector3<f64>,
    inertia: &Vector3<f64>,
    dt: f64,
) -> UnitQuaternion<f64> {
    let mut q = q;
    for (axis, h) in [(0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)] {
        let lb = q.inverse_transform_vector(l);
        let theta = h * dt * lb[axis] / inertia[axis];
        let rot = UnitQuaternion::from_axis_angle(&Vector3::ith_axis(axis), theta);
        q *= rot;
    }
    q.renormalize();
    q
}
