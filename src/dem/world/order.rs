//! Bodies renumbered along a space-filling curve (issue 7's linear cost). The contact pass
//! reads both spheres of every candidate pair and the gather every pair of a body; with
//! bodies numbered in the order they were placed, a large packing's neighbours lie
//! thousands of entries apart and every such read leaves the caches. In Morton order of
//! their cells, neighbours in space are mostly neighbours in memory.
//!
//! Only large worlds are renumbered (a small one fits in the caches in any order, and the
//! study's reference runs keep their bits); the order is a function of the positions and
//! the current order, so the same on any number of threads.

use super::World;
use crate::dem::bodies::{inverse, permute};
use crate::dem::rows::csr;

/// Worlds with fewer bodies keep their order.
pub const REORDER_MIN_BODIES: usize = 8192;
/// Contact-list rebuilds between two renumberings.
pub const REORDER_INTERVAL: u64 = 50;

impl World {
    pub(super) fn reorder_due(&self) -> bool {
        self.potential.is_none()
            && self.bodies.len() >= REORDER_MIN_BODIES
            && self.rebuilds.is_multiple_of(REORDER_INTERVAL)
    }

    /// Renumbers the bodies (and so their spheres) in Morton order of the cells of a grid
    /// one sphere diameter wide; every list that names a body or a sphere follows, and the
    /// pair list is sorted again by its spheres. Called at a rebuild, with the layout current.
    pub(super) fn reorder_bodies(&mut self) {
        let b = &self.bodies;
        let n = b.len();
        let h = 2.0
            * self
                .spheres
                .radius
                .iter()
                .copied()
                .fold(f64::MIN_POSITIVE, f64::max);
        let lo = b
            .position
            .iter()
            .fold(nalgebra::Vector3::repeat(f64::INFINITY), |lo, p| lo.inf(p));
        let code = |k: usize| {
            let c = (b.position[k] - lo) / h;
            morton(c.map(|v| (v.max(0.0) as u64).min(MORTON_MAX)))
        };
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.sort_by_cached_key(|&k| (code(k as usize), k));
        if order.iter().enumerate().all(|(k, &o)| o as usize == k) {
            return;
        }

        // Spheres: body after body in the new order, members in their order.
        let (first, members) = csr(
            n,
            self.spheres
                .body
                .iter()
                .enumerate()
                .map(|(i, &k)| (k, i as u32)),
        );
        let sphere_order: Vec<u32> = order
            .iter()
            .flat_map(|&k| &members[first[k as usize] as usize..first[k as usize + 1] as usize])
            .copied()
            .collect();
        let new_sphere = inverse(&sphere_order);
        self.bodies.permute(&order);
        self.spheres.permute(&sphere_order, &inverse(&order));
        if self.built_sphere_pos.len() == sphere_order.len() {
            permute(&mut self.built_sphere_pos, &sphere_order);
        }

        // Pairs keep their orientation (smaller key first) and are sorted again by their
        // spheres' new indices, the order the merge with the next candidates needs.
        self.pairs.renumber_spheres(&new_sphere);
        // Wall slots are sorted by (wall, sphere key): only the index changes.
        for w in &mut self.wall_slots {
            w.sphere = new_sphere[w.sphere as usize];
        }
        self.build_adjacency();
    }
}

/// Largest cell coordinate a 64-bit Morton code holds (21 bits per axis).
const MORTON_MAX: u64 = (1 << 21) - 1;

/// Interleaves the bits of the three coordinates (x lowest).
fn morton(c: nalgebra::Vector3<u64>) -> u64 {
    let spread = |mut v: u64| {
        v &= MORTON_MAX;
        v = (v | (v << 32)) & 0x001f_0000_0000_ffff;
        v = (v | (v << 16)) & 0x001f_0000_ff00_00ff;
        v = (v | (v << 8)) & 0x100f_00f0_0f00_f00f;
        v = (v | (v << 4)) & 0x10c3_0c30_c30c_30c3;
        (v | (v << 2)) & 0x1249_2492_4924_9249
    };
    spread(c.x) | (spread(c.y) << 1) | (spread(c.z) << 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// `(uid a, member a, uid b or -1 - wall, member b)`.
    type Partners = (u32, u32, i64, u32);

    /// Contacts keyed by their partners: (force on a, overlap).
    fn contacts_by_uid(w: &World) -> BTreeMap<Partners, ([f64; 3], f64)> {
        let uid = |k: usize| w.bodies().uid[k];
        w.contacts()
            .map(|c| {
                let (other, member) = match c.other {
                    crate::dem::Partner::Body { index, member } => (uid(index) as i64, member),
                    crate::dem::Partner::Wall(k) => (-(k as i64) - 1, 0),
                };
                let f = c.force_on_a;
                (
                    (uid(c.body_a), c.member_a, other, member),
                    ([f.x, f.y, f.z], c.overlap),
                )
            })
            .collect()
    }

    /// Renumbering changes no body and no contact: the same bodies by uid, the same
    /// contacts with the same springs, and the next step's contact forces (computed from the
    /// same positions) bit for bit the same; the contact list stays sorted by its spheres.
    #[test]
    fn renumbering_keeps_every_body_and_contact() {
        let mut w = super::super::lattice_box(3);
        w.run(1500).unwrap();
        let mut renumbered = w.clone();
        renumbered.reorder_bodies();
        assert_ne!(renumbered.bodies().uid, w.bodies().uid, "the order changed");
        let by_uid = |w: &World| {
            let b = w.bodies();
            let mut v: Vec<_> = (0..b.len())
                .map(|k| {
                    (
                        b.uid[k],
                        b.position[k],
                        b.velocity[k],
                        b.angular_momentum[k],
                    )
                })
                .collect();
            v.sort_by_key(|e| e.0);
            v
        };
        assert_eq!(by_uid(&renumbered), by_uid(&w));
        assert_eq!(contacts_by_uid(&renumbered), contacts_by_uid(&w));
        assert!(!contacts_by_uid(&w).is_empty());
        let ab = &renumbered.pairs.ab;
        assert!(ab.windows(2).all(|p| {
            let s = |(a, b): (u32, u32)| (a.min(b), a.max(b));
            s(p[0]) < s(p[1])
        }));
        w.step().unwrap();
        renumbered.step().unwrap();
        assert_eq!(contacts_by_uid(&renumbered), contacts_by_uid(&w));
        let (e1, e2) = (w.energy(), renumbered.energy());
        assert!((e1.total - e2.total).abs() <= 1e-12 * e1.total.abs().max(1e-12));
    }

    #[test]
    fn morton_interleaves_bits() {
        let m = |x, y, z| morton(nalgebra::Vector3::new(x, y, z));
        assert_eq!(m(1, 0, 0), 0b001);
        assert_eq!(m(0, 1, 0), 0b010);
        assert_eq!(m(0, 0, 1), 0b100);
        assert_eq!(m(3, 0, 0), 0b001_001);
        assert_eq!(m(MORTON_MAX, MORTON_MAX, MORTON_MAX), (1u64 << 63) - 1);
    }
}
