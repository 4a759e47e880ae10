//! The sphere pairs' contact pass: per candidate, the sphere–sphere geometry, then the one
//! contact law (docs/physics.md#contact-law).
//!
//! One pass over the candidates, a block at a time: it marks the pairs of the block that
//! start touching, then evaluates the block's contacts kept in candidate order (all of them
//! after a rebuild), their spheres still in the caches (a large packing's candidates do not
//! stay there between two passes over all of them). A second pass evaluates the contacts
//! opened since the last rebuild, those just marked included. What the contacts dissipate
//! is summed per block and the blocks' books in order: the same sum on any number of
//! threads, without 16 bytes of books per contact to stream every step.

use super::World;
use super::pairs::{BOOK_BLOCK, NO_CONTACT, OPENING, PAIR_BLOCK};
use super::sleep::WakeFlags;
use crate::dem::bodies::{Bodies, Spheres};
use crate::dem::contact::evaluate::{Partners, evaluate};
use crate::dem::contact::geometry::sphere_sphere;
use crate::dem::contact::id::Worst;
use crate::dem::contact::law::{Law, effective_radius, with_law};
use crate::dem::contact::linear::{ContactState, Dissipation};
use crate::dem::contact::{ContactId, ContactOut};
use crate::dem::params::Params;
use crate::dem::pieces::Pieces;
use crate::dem::split::{BOOK_PIECE_BLOCKS, PAIR_PIECE_BLOCKS, piece};
use rayon::prelude::*;

/// What a sphere pair's contact reads.
#[derive(Clone, Copy)]
struct PairInputs<'a, L> {
    s: &'a Spheres,
    b: &'a Bodies,
    p: &'a Params,
    law: L,
    wake: &'a WakeFlags,
}

impl World {
    /// The contact law over all sphere pairs; returns the largest overlap ratio and where.
    pub(super) fn sphere_pair_pass(&mut self) -> Worst {
        with_law!(self.params.contact.law(), law => self.sphere_pair_pass_with(law))
    }

    fn sphere_pair_pass_with<L: Law>(&mut self, law: L) -> Worst {
        let inputs = PairInputs {
            s: &self.spheres,
            b: &self.bodies,
            p: &self.params,
            law,
            wake: &self.wake,
        };
        let parts = self.pairs.pass_parts();
        let ab = parts.ab;
        let blocks = (
            parts.contact.par_chunks_mut(PAIR_BLOCK),
            Pieces::new(parts.state, parts.bounds),
            Pieces::new(parts.out, parts.bounds),
            Pieces::new(parts.owner, parts.bounds),
            parts.books.par_iter_mut(),
        );
        let none = Worst::none(ContactId::SpherePair(0));
        let (worst, opening) = blocks
            .into_par_iter()
            .with_min_len(piece(PAIR_PIECE_BLOCKS))
            .enumerate()
            .map(|(block, (marks, states, outs, owners, book))| {
                let opening = mark_opening(inputs, &ab[block * PAIR_BLOCK..], marks);
                // The block's contacts, their candidates' spheres still in the caches.
                (contact_run(inputs, ab, states, outs, owners, book), opening)
            })
            .reduce(|| (none, 0), |a, b| (a.0.max(b.0), a.1 + b.1));
        if opening > 0 {
            self.pairs.open_marked();
        }
        let (ab, state, out, owner, books) = self.pairs.appended_mut();
        let worst = (
            state.par_chunks_mut(BOOK_BLOCK),
            out.par_chunks_mut(BOOK_BLOCK),
            owner.par_chunks(BOOK_BLOCK),
            books.par_iter_mut(),
        )
            .into_par_iter()
            .with_min_len(piece(BOOK_PIECE_BLOCKS))
            .map(|(states, outs, owners, book)| contact_run(inputs, ab, states, outs, owners, book))
            .reduce(|| worst, Worst::max);
        for book in self.pairs.books.iter() {
            self.ledger.contacts.dissipated += *book;
        }
        worst
    }
}

/// Marks the candidates of a block without a contact that start touching (they get one,
/// evaluated after this pass); frozen pairs stay as they are. Returns how many it marked.
/// The distance of every candidate, so that the rare branch is the only one (testing for a
/// contact first mispredicted for a third of them).
#[inline]
fn mark_opening<L>(sc: PairInputs<L>, ab: &[(u32, u32)], marks: &mut [u32]) -> usize {
    let (s, b) = (sc.s, sc.b);
    let mut opening = 0usize;
    for (c, &(i, j)) in marks.iter_mut().zip(ab) {
        let (i, j) = (i as usize, j as usize);
        let rsum = s.radius[i] + s.radius[j];
        let touch = (s.position[j] - s.position[i]).norm_squared() < rsum * rsum;
        if !(touch & (*c == NO_CONTACT)) {
            continue;
        }
        if !(b.asleep[s.body[i] as usize] && b.asleep[s.body[j] as usize]) {
            *c = OPENING;
            opening += 1;
        }
    }
    opening
}

/// A run of contacts in order, with their candidates: the largest overlap ratio, and what
/// they dissipated into their book.
#[inline]
fn contact_run<L: Law>(
    sc: PairInputs<L>,
    ab: &[(u32, u32)],
    states: &mut [ContactState],
    outs: &mut [ContactOut],
    owners: &[u32],
    book: &mut Dissipation,
) -> Worst {
    let (mut worst, mut sum) = (
        Worst::none(ContactId::SpherePair(0)),
        Dissipation::default(),
    );
    for ((state, out), &k) in states.iter_mut().zip(outs).zip(owners) {
        let (ratio, dissipated) = pair_contact(sc, state, out, ab[k as usize]);
        worst = worst.max(Worst {
            ratio,
            at: ContactId::SpherePair(k),
        });
        sum += dissipated;
    }
    *book = sum;
    worst
}

/// The contact of spheres `(i, j)`: its overlap ratio (0 apart) and what it dissipated.
#[inline]
fn pair_contact<L: Law>(
    sc: PairInputs<L>,
    state: &mut ContactState,
    out: &mut ContactOut,
    (i, j): (u32, u32),
) -> (f64, Dissipation) {
    let (s, b, p) = (sc.s, sc.b, sc.p);
    let (i, j) = (i as usize, j as usize);
    let d = s.position[j] - s.position[i];
    let (ri, rj) = (s.radius[i], s.radius[j]);
    let rsum = ri + rj;
    let dist2 = d.norm_squared();
    if dist2 >= rsum * rsum {
        // Nothing for a contact already apart.
        return (0.0, state.release(out, p.dt));
    }
    let (ba, bb) = (s.body[i] as usize, s.body[j] as usize);
    let (sa, sb) = (b.asleep[ba], b.asleep[bb]);
    if sa && sb {
        // Both frozen: spring and force stay as they were.
        return (0.0, Dissipation::default());
    }
    let g = sphere_sphere(&s.position[i], ri, rj, &d, dist2);
    if sa != sb {
        // A body faster than the wake speed wakes the sleeper it touches.
        let (sleeper, awake) = if sa { (ba, bb) } else { (bb, ba) };
        if let Some(rule) = &p.sleep
            && rule.wakes(&b.velocity[awake])
        {
            sc.wake.request(sleeper);
        }
    }
    let partners = Partners::Bodies {
        a: ba,
        b: bb,
        key_a: s.key[i],
        key_b: s.key[j],
    };
    let r_eff = effective_radius(ri, rj);
    let e = evaluate(p, b, &sc.law, state, out, &g, partners, ri.min(rj), r_eff);
    (e.ratio, e.dissipated)
}
