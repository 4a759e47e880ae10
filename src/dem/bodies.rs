//! Body state as struct-of-arrays, and the member spheres derived from it.

use super::shape::ClumpTemplate;
use nalgebra::{UnitQuaternion, Vector3};

/// Rigid bodies (clumps). Velocities and angular momenta live at half steps (leapfrog).
#[derive(Clone, Debug, Default)]
pub struct Bodies {
    /// Stable identity of each body within a run (survives removals).
    pub uid: Vec<u32>,
    pub template: Vec<u32>,
    pub position: Vec<Vector3<f64>>,
    /// Rotation from the template's principal frame to the world frame.
    pub orientation: Vec<UnitQuaternion<f64>>,
    pub velocity: Vec<Vector3<f64>>,
    /// Angular momentum in the world frame (what a torque-free body keeps exactly).
    pub angular_momentum: Vec<Vector3<f64>>,
    /// Angular velocity in the world frame, derived from the angular momentum.
    pub angular_velocity: Vec<Vector3<f64>>,
    pub mass: Vec<f64>,
    /// Principal moments of inertia, kg m^2.
    pub inertia: Vec<Vector3<f64>>,
    /// Net force of the last step (contacts and gravity, before local damping), N.
    pub force: Vec<Vector3<f64>>,
    /// Kinetic energy at the last full step, `m v(t-dt/2).v(t+dt/2) / 2` plus its rotational
    /// analogue: the leapfrog-consistent value the energy balance uses (it can dip below zero
    /// for an instant at a rebound).
    pub kinetic_at_step: Vec<f64>,
    /// Energy this body has lost to local damping, J.
    pub damping_dissipated: Vec<f64>,
    /// Frozen by the sleep rule (`world::sleep`): not integrated, velocities zero.
    pub asleep: Vec<bool>,
    /// Consecutive steps the body has been calm by the sleep rule.
    pub calm_steps: Vec<u32>,
}

impl Bodies {
    pub fn len(&self) -> usize {
        self.uid.len()
    }

    pub fn is_empty(&self) -> bool {
        self.uid.is_empty()
    }

    /// Offset of member `member` of body `k` from the body's centre of mass, world frame:
    /// the member's offset in its template's principal frame (`templates`, the world's),
    /// rotated by the body. What the step adds to the body's position to place the sphere.
    /// Always inlined: called once per sphere per step, from another module than its own.
    #[inline(always)]
    pub fn member_arm(&self, templates: &[ClumpTemplate], k: usize, member: u32) -> Vector3<f64> {
        let t = &templates[self.template[k] as usize];
        self.orientation[k].transform_vector(&t.members[member as usize].offset)
    }

    /// World angular velocity from world angular momentum: `omega = R I^-1 R^T L`.
    #[inline]
    pub fn omega_of(
        q: &UnitQuaternion<f64>,
        inertia: &Vector3<f64>,
        l: &Vector3<f64>,
    ) -> Vector3<f64> {
        let lb = q.inverse_transform_vector(l);
        q.transform_vector(&lb.component_div(inertia))
    }

    /// Keeps the bodies for which `keep[i]` is true, in their order.
    pub fn retain(&mut self, keep: &[bool]) {
        for c in self.columns() {
            c.retain_by(keep);
        }
    }

    /// Renumbers the bodies: body `k` becomes what body `order[k]` was.
    pub fn permute(&mut self, order: &[u32]) {
        for c in self.columns() {
            c.permute(order);
        }
    }

    /// Every per-body array, so that removal and renumbering cannot miss one.
    fn columns(&mut self) -> [&mut dyn Column; 14] {
        [
            &mut self.uid,
            &mut self.template,
            &mut self.position,
            &mut self.orientation,
            &mut self.velocity,
            &mut self.angular_momentum,
            &mut self.angular_velocity,
            &mut self.mass,
            &mut self.inertia,
            &mut self.force,
            &mut self.kinetic_at_step,
            &mut self.damping_dissipated,
            &mut self.asleep,
            &mut self.calm_steps,
        ]
    }
}

/// Member spheres in world coordinates, laid out body after body.
#[derive(Clone, Debug, Default)]
pub struct Spheres {
    pub body: Vec<u32>,
    pub member: Vec<u32>,
    pub radius: Vec<f64>,
    /// Stable key `uid << 8 | member`, the sphere's identity for contacts.
    pub key: Vec<u64>,
    /// Centre, world frame. The offset from the body's centre is not kept: nothing in the
    /// step reads it, and in a large packing writing it every step was a stream of its own
    /// (see [`Bodies::member_arm`]).
    pub position: Vec<Vector3<f64>>,
}

impl Spheres {
    pub fn len(&self) -> usize {
        self.body.len()
    }

    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }

    pub fn key_of(uid: u32, member: u32) -> u64 {
        ((uid as u64) << 8) | member as u64
    }

    /// Keeps the spheres with `keep[i]`, in their order; their bodies renumbered by
    /// `new_body[old]`.
    pub fn retain(&mut self, keep: &[bool], new_body: &[u32]) {
        for c in self.columns() {
            c.retain_by(keep);
        }
        self.renumber_bodies(new_body);
    }

    /// Sphere `i` becomes what sphere `order[i]` was; bodies renumbered by `new_body[old]`.
    pub fn permute(&mut self, order: &[u32], new_body: &[u32]) {
        for c in self.columns() {
            c.permute(order);
        }
        self.renumber_bodies(new_body);
    }

    fn renumber_bodies(&mut self, new_body: &[u32]) {
        for k in &mut self.body {
            *k = new_body[*k as usize];
        }
    }

    fn columns(&mut self) -> [&mut dyn Column; 5] {
        [
            &mut self.body,
            &mut self.member,
            &mut self.radius,
            &mut self.key,
            &mut self.position,
        ]
    }
}

/// One struct-of-arrays column, reordered with its siblings.
pub(crate) trait Column {
    fn retain_by(&mut self, keep: &[bool]);
    fn permute(&mut self, order: &[u32]);
}

impl<T> Column for Vec<T> {
    fn retain_by(&mut self, keep: &[bool]) {
        retain_by(self, keep);
    }

    fn permute(&mut self, order: &[u32]) {
        permute(self, order);
    }
}

/// Keeps the items `v[i]` with `keep[i]`, in their order.
pub(crate) fn retain_by<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        keep[i - 1]
    });
}

/// New indices of the items kept by `mask` (in order), `u32::MAX` for the others.
pub(crate) fn renumber(mask: &[bool]) -> Vec<u32> {
    let mut next = 0u32;
    mask.iter()
        .map(|&m| {
            let i = next;
            next += m as u32;
            if m { i } else { u32::MAX }
        })
        .collect()
}

/// The inverse of a permutation: `inverse(order)[order[k]] == k`.
pub(crate) fn inverse(order: &[u32]) -> Vec<u32> {
    let mut inv = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        inv[old as usize] = new as u32;
    }
    inv
}

/// Reorders `v` in place so that item `k` is what item `order[k]` was (`order` a
/// permutation): one swap per item along each cycle, no second copy of `v`.
pub(crate) fn permute<T>(v: &mut [T], order: &[u32]) {
    assert_eq!(v.len(), order.len());
    let mut done = vec![false; v.len()];
    for start in 0..v.len() {
        let mut k = start;
        while !done[k] {
            done[k] = true;
            let from = order[k] as usize;
            if from == start {
                break;
            }
            v.swap(k, from);
            k = from;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::seq::SliceRandom;

    #[test]
    fn permute_in_place_matches_a_gather() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for n in [0usize, 1, 2, 3, 10, 257] {
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.shuffle(&mut rng);
            let original: Vec<u64> = (0..n as u64).map(|k| 100 + k).collect();
            let mut v = original.clone();
            permute(&mut v, &order);
            let expect: Vec<u64> = order.iter().map(|&o| original[o as usize]).collect();
            assert_eq!(v, expect, "n = {n}");
        }
    }
}
