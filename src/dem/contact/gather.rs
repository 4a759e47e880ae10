//! The one gather: each body sums the outputs of its contacts, store by store, in the order
//! of its entries (sorted by slot when the lists are built), so that the floating-point sums
//! are the same on any number of threads.

use super::ContactOut;
use crate::dem::rows::csr;
use nalgebra::Vector3;

/// Each body's entries in a contact store: for body `k`, `entries[start[k]..start[k + 1]]`;
/// an entry is `(index << 1) | side`, `side` 1 where the body takes the output's force as it
/// is (the second body of a pair, the body of a wall contact) and 0 where it takes the
/// opposite.
#[derive(Clone, Debug, Default)]
pub(crate) struct Adjacency {
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Adjacency {
    /// From `(body, entry)` items; each body's entries in the items' order.
    pub fn build(n_bodies: usize, items: impl Iterator<Item = (u32, u32)> + Clone) -> Self {
        let (start, entries) = csr(n_bodies, items);
        Self { start, entries }
    }

    #[inline]
    pub fn of(&self, k: usize) -> &[u32] {
        &self.entries[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// The entry of a store's `index` for the body that takes the force as it is (`takes`) or
/// its opposite.
#[inline]
pub(crate) fn entry(index: usize, takes: bool) -> u32 {
    ((index as u32) << 1) | takes as u32
}

/// A contact store's outputs, by the index an entry names.
pub(crate) trait Outputs {
    fn output(&self, index: usize) -> &ContactOut;
}

/// Adds body `k`'s contact forces of one store to `f`, and their torques about the body's
/// centre `x` to `t`. No branch per entry: a contact apart has a zero output.
#[inline]
pub(crate) fn gather(
    by_body: &Adjacency,
    store: &impl Outputs,
    k: usize,
    x: &Vector3<f64>,
    f: &mut Vector3<f64>,
    t: &mut Vector3<f64>,
) {
    for &e in by_body.of(k) {
        let out = store.output((e >> 1) as usize);
        let sign = if e & 1 == 1 { 1.0 } else { -1.0 };
        let fc = out.force * sign;
        *f += fc;
        *t += (out.point - *x).cross(&fc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Two([ContactOut; 2]);

    impl Outputs for Two {
        fn output(&self, index: usize) -> &ContactOut {
            &self.0[index]
        }
    }

    #[test]
    fn a_pair_pushes_its_bodies_apart_with_opposite_torques_about_each() {
        let out = ContactOut {
            force: Vector3::new(0.0, 0.0, 1.0),
            point: Vector3::new(1.0, 0.0, 0.0),
        };
        let store = Two([out, ContactOut::default()]);
        // Body 0 is the first partner of contact 0, body 1 the second.
        let adj = Adjacency::build(2, [(0, entry(0, false)), (1, entry(0, true))].into_iter());
        let (mut f0, mut t0) = (Vector3::zeros(), Vector3::zeros());
        gather(&adj, &store, 0, &Vector3::zeros(), &mut f0, &mut t0);
        let (mut f1, mut t1) = (Vector3::zeros(), Vector3::zeros());
        gather(
            &adj,
            &store,
            1,
            &Vector3::new(2.0, 0.0, 0.0),
            &mut f1,
            &mut t1,
        );
        assert_eq!(f0 + f1, Vector3::zeros());
        assert_eq!(t0, Vector3::new(0.0, 1.0, 0.0));
        assert_eq!(t1, Vector3::new(0.0, 1.0, 0.0));
    }
}
