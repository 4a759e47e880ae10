//! Bodies renumbered in slabs across the longest axis, so that the cost per sphere stays
//! flat with size. The contact pass reads both spheres of every candidate pair and the
//! gather every pair of a body; with bodies numbered in the order they were placed, a large
//! packing's neighbours lie thousands of entries apart and every such read leaves the
//! caches. Numbered by cells along the longest axis first, then the second, then the
//! shortest, a body's neighbours lie within about one slab of cells of it in memory, which
//! stays in a core's cache while the contact pass sweeps through it. (A Morton order puts
//! 4 % of a 50,000-grain packing's partners more than 16,384 spheres away, and runs about
//! 3 % slower there than the slabs: docs/performance.md.)
//!
//! Only large worlds are renumbered (a small one fits in the caches in any order, and the
//! study's reference runs keep their bits); the order is a function of the positions and
//! the current order, so the same on any number of threads.

use super::World;
use crate::dem::bodies::{inverse, permute};
use crate::dem::rows::csr;
use nalgebra::Vector3;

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

    /// Renumbers the bodies (and so their spheres) in slab order of the cells of a grid one
    /// sphere diameter wide; every list that names a body or a sphere follows, and the pair
    /// list is sorted again by its spheres. Called at a rebuild, with the layout current.
    pub(super) fn reorder_bodies(&mut self) {
        let b = &self.bodies;
        let n = b.len();
        let grid = SlabGrid::of(self);
        let code = |k: usize| grid.code(&b.position[k]);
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
        for w in &mut self.sphere_walls.slots {
            w.a = new_sphere[w.a as usize];
        }
        self.index_bodies();
    }
}

/// Largest cell coordinate a code holds (21 bits per axis).
const CELL_MAX: u64 = (1 << 21) - 1;

/// Cells one sphere diameter wide over the bodies' positions, and the axes from the longest
/// extent to the shortest.
struct SlabGrid {
    lo: Vector3<f64>,
    h: f64,
    axes: [usize; 3],
}

impl SlabGrid {
    fn of(w: &World) -> Self {
        let h = 2.0 * (w.spheres.radius.iter().copied()).fold(f64::MIN_POSITIVE, f64::max);
        let p = &w.bodies.position;
        let lo = p
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |lo, p| lo.inf(p));
        let hi = p
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |hi, p| hi.sup(p));
        let extent = hi - lo;
        let mut axes = [0, 1, 2];
        // Stable: equal extents keep x, y, z order.
        axes.sort_by(|&a, &b| extent[b].total_cmp(&extent[a]));
        Self { lo, h, axes }
    }

    fn cell(&self, p: &Vector3<f64>, axis: usize) -> u64 {
        (((p[axis] - self.lo[axis]) / self.h).max(0.0) as u64).min(CELL_MAX)
    }

    /// The cell along the longest axis.
    fn slab(&self, p: &Vector3<f64>) -> u64 {
        self.cell(p, self.axes[0])
    }

    /// Sorts by slab, then by the cell along the second axis, then the third.
    fn code(&self, p: &Vector3<f64>) -> u64 {
        let [_, b, c] = self.axes;
        (self.slab(p) << 42) | (self.cell(p, b) << 21) | self.cell(p, c)
    }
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

    /// The numbering follows the slabs, and every candidate pair lies within a few slabs:
    /// so each sphere's partners are at most a few slabs' spheres ahead of it in memory.
    #[test]
    fn renumbered_bodies_lie_in_slabs_with_their_partners_near() {
        let mut w = super::super::lattice_box(5);
        w.run(1500).unwrap();
        w.reorder_bodies();
        let grid = SlabGrid::of(&w);
        let slab_of_sphere: Vec<u64> = (w.spheres.body.iter())
            .map(|&k| grid.slab(&w.bodies.position[k as usize]))
            .collect();
        assert!(slab_of_sphere.windows(2).all(|s| s[0] <= s[1]));
        let slabs = slab_of_sphere.last().unwrap() - slab_of_sphere[0] + 1;
        assert!(slabs >= 8, "a column of {slabs} slabs");
        assert!(!w.pairs.ab.is_empty());
        // A clump is about two sphere diameters across: partners' centres are at most about
        // three cells apart along any axis.
        for &(a, b) in &w.pairs.ab {
            let (sa, sb) = (slab_of_sphere[a as usize], slab_of_sphere[b as usize]);
            assert!(
                sa.abs_diff(sb) <= 3,
                "spheres {a} and {b}: slabs {sa} and {sb}"
            );
        }
    }

    #[test]
    fn slab_codes_sort_by_the_longest_axis_first() {
        let mut w = super::super::lattice_box(5);
        w.run(10).unwrap();
        let grid = SlabGrid::of(&w);
        // The lattice box is a column: z is its longest extent.
        assert_eq!(grid.axes[0], 2);
        let [a, b, c] = grid.axes;
        let at = |cells: [(usize, f64); 3]| {
            let mut p = grid.lo;
            for (axis, cell) in cells {
                p[axis] += cell * grid.h;
            }
            grid.code(&p)
        };
        // One cell further along the longest axis outweighs five along the others...
        assert!(at([(a, 0.5), (b, 5.5), (c, 5.5)]) < at([(a, 1.5), (b, 0.5), (c, 0.5)]));
        // ...and one along the second outweighs five along the third.
        assert!(at([(a, 1.5), (b, 0.5), (c, 5.5)]) < at([(a, 1.5), (b, 1.5), (c, 0.5)]));
        assert!(at([(a, 1.5), (b, 1.5), (c, 0.5)]) < at([(a, 1.5), (b, 1.5), (c, 1.5)]));
    }
}
