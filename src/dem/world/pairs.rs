//! The sphere–sphere contact set of a clump world: the broad phase's candidate pairs, and
//! contact state only for the pairs that touch.
//!
//! Most candidates (two per sphere) never touch (0.6 contacts per sphere in a dense
//! packing). The contact pass reads every candidate's spheres, but the state (spring,
//! properties: 64 bytes, one cache line) and output of the touching ones only; kept in their
//! own dense arrays, those are read in order instead of scattered over a list three times
//! as long, which in a large packing no longer fits in the caches (so the cost per sphere
//! stays flat with size).
//!
//! Contacts are stored in candidate order at each rebuild; a pair that starts touching in
//! between gets a contact appended at the end (in candidate order, so the same on any
//! number of threads). A contact whose pair has parted keeps its state until the next
//! rebuild (it may touch again), and is then closed: a parted state holds nothing the law
//! reads again except the drawn properties, which are drawn again from the same seed.

use crate::dem::bodies::{inverse, permute, renumber, retain_by};
use crate::dem::contact::gather::{Adjacency, Outputs, entry};
use crate::dem::contact::linear::{ContactState, Dissipation};
use crate::dem::contact::{ContactOut, NO_FORCE};
use crate::dem::split::{CANDIDATE_PIECE, piece};
use rayon::prelude::*;

/// `SpherePairs::contact` of a candidate without contact state.
pub(super) const NO_CONTACT: u32 = u32::MAX;
/// `SpherePairs::contact` of a candidate the contact pass found touching, until
/// [`SpherePairs::open_marked`] gives it a contact (a mark, where a list of them would be
/// allocated every step).
pub(super) const OPENING: u32 = u32::MAX - 1;
/// Candidates per block of the contact pass: a block's contacts in candidate order are one
/// run of the contact arrays, and what they dissipate one entry of [`SpherePairs::books`].
pub(super) const PAIR_BLOCK: usize = 1024;
/// Contacts per block of the pass over the contacts opened since the last rebuild (one entry
/// of the books each, after the candidate blocks').
pub(super) const BOOK_BLOCK: usize = 512;

#[derive(Clone, Debug, Default)]
pub(super) struct SpherePairs {
    /// Candidate pairs `(a, b)`, `a` the sphere with the smaller key (the keys are the
    /// pair's identity), sorted by `(min(a, b), max(a, b))`, the broad phase's order.
    pub ab: Vec<(u32, u32)>,
    /// Each candidate's contact, or [`NO_CONTACT`].
    pub contact: Vec<u32>,
    /// Per contact: its state, its output (read by the gather) and its candidate.
    pub state: Vec<ContactState>,
    pub out: Vec<ContactOut>,
    pub owner: Vec<u32>,
    /// What each block of the contact pass dissipated in the last step (a buffer, summed
    /// into the ledger).
    pub books: Vec<Dissipation>,
    /// Contacts `..ordered` are in candidate order (as a rebuild leaves them); those after
    /// were opened since, appended.
    ordered: usize,
    /// Candidate block `b`'s contacts among the ordered ones:
    /// `block_first[b]..block_first[b + 1]`.
    block_first: Vec<u32>,
    /// Each body's candidates, in candidate order (the gather's).
    pub by_body: Adjacency,
}

impl Outputs for SpherePairs {
    #[inline]
    fn output(&self, k: usize) -> &ContactOut {
        self.gather_out(k)
    }
}

/// The contact pass's share of the pairs: the candidates, and for each block of them its
/// marks, its contacts in candidate order (`bounds[b]..bounds[b + 1]` for block `b`) and
/// its book.
pub(super) struct PassParts<'a> {
    pub ab: &'a [(u32, u32)],
    pub contact: &'a mut [u32],
    pub state: &'a mut [ContactState],
    pub out: &'a mut [ContactOut],
    pub owner: &'a [u32],
    pub books: &'a mut [Dissipation],
    pub bounds: &'a [u32],
}

impl SpherePairs {
    pub fn len(&self) -> usize {
        self.ab.len()
    }

    /// Candidate `k`'s output for the gather: its contact's, or [`NO_FORCE`] where it has
    /// none. A contact that is not touching has a zero output too (released, or opened and
    /// apart), so no flag needs testing. The gather adds every candidate's output instead
    /// of branching on each (a branch it mispredicted for a third of them); a sum that
    /// starts at +0.0 and only adds can never be -0.0, so adding zeros changes no bit of it.
    #[inline]
    pub fn gather_out(&self, k: usize) -> &ContactOut {
        self.out.get(self.contact[k] as usize).unwrap_or(&NO_FORCE)
    }

    /// Each body's entries, in candidate order; `body` maps a sphere to its body.
    pub fn index_bodies(&mut self, n_bodies: usize, body: impl Fn(u32) -> u32) {
        let ab = &self.ab;
        self.by_body = Adjacency::build(
            n_bodies,
            ab.iter()
                .enumerate()
                .flat_map(|(k, &(a, b))| [(body(a), entry(k, false)), (body(b), entry(k, true))]),
        );
    }

    /// Candidate `k`'s contact state, if it has one.
    pub fn state_of(&self, k: usize) -> Option<&ContactState> {
        let c = self.contact[k];
        (c != NO_CONTACT).then(|| &self.state[c as usize])
    }

    /// Splits the pairs for the contact pass: the candidate blocks with their contacts in
    /// candidate order and the first books. The contacts opened since the last rebuild go to
    /// a second pass after [`Self::open_marked`] (see [`Self::appended_mut`]).
    pub fn pass_parts(&mut self) -> PassParts<'_> {
        let n_blocks = self.ab.len().div_ceil(PAIR_BLOCK);
        if self.block_first.len() != n_blocks + 1 {
            // Candidates set without a rebuild (a world before its first, a test).
            self.index_blocks();
        }
        self.books.resize(n_blocks, Dissipation::default());
        let ordered = self.ordered;
        PassParts {
            ab: &self.ab,
            contact: &mut self.contact,
            state: &mut self.state[..ordered],
            out: &mut self.out[..ordered],
            owner: &self.owner[..ordered],
            books: &mut self.books,
            bounds: &self.block_first,
        }
    }

    /// The contacts opened since the last rebuild, with their candidates, and a book for
    /// each [`BOOK_BLOCK`] of them (after the candidate blocks' books).
    #[allow(clippy::type_complexity)]
    pub fn appended_mut(
        &mut self,
    ) -> (
        &[(u32, u32)],
        &mut [ContactState],
        &mut [ContactOut],
        &[u32],
        &mut [Dissipation],
    ) {
        let n_blocks = self.ab.len().div_ceil(PAIR_BLOCK);
        let o = self.ordered;
        let n = self.state.len() - o;
        self.books
            .resize(n_blocks + n.div_ceil(BOOK_BLOCK), Dissipation::default());
        (
            &self.ab,
            &mut self.state[o..],
            &mut self.out[o..],
            &self.owner[o..],
            &mut self.books[n_blocks..],
        )
    }

    /// Finds the contacts in candidate order (the longest run of increasing candidates from
    /// the first contact) and where each candidate block's start among them; called
    /// whenever the candidates or the contacts are renumbered.
    fn index_blocks(&mut self) {
        let run = 1 + self.owner.windows(2).take_while(|p| p[0] < p[1]).count();
        self.ordered = run.min(self.owner.len());
        self.index_block_starts();
    }

    /// Where each candidate block starts among the ordered contacts.
    fn index_block_starts(&mut self) {
        let ordered = &self.owner[..self.ordered];
        self.block_first.clear();
        self.block_first.extend(
            (0..=self.ab.len().div_ceil(PAIR_BLOCK))
                .map(|b| ordered.partition_point(|&k| (k as usize) < b * PAIR_BLOCK) as u32),
        );
    }

    /// Gives a fresh contact, appended in candidate order, to every candidate the contact
    /// pass marked [`OPENING`] (it starts touching).
    pub fn open_marked(&mut self) {
        for k in 0..self.ab.len() {
            if self.contact[k] == OPENING {
                self.open(k as u32);
            }
        }
    }

    /// Candidate `k` starts touching: a fresh contact, appended.
    pub fn open(&mut self, k: u32) {
        self.contact[k as usize] = self.state.len() as u32;
        self.state.push(ContactState::default());
        self.out.push(ContactOut::default());
        self.owner.push(k);
    }

    /// The contacts as a saved world keeps them: each one's candidate, in contact order, and
    /// how many of the first are in candidate order (the rest were opened since).
    pub fn layout(&self) -> (&[u32], usize) {
        (&self.owner, self.ordered)
    }

    /// Gives the candidates their saved contacts in the saved order (`contacts`: candidate,
    /// state, output), the first `ordered` of them in candidate order, so that every block
    /// of the contact pass sums what it dissipates as the saved world's did; for a restored
    /// world, right after its first rebuild (no contacts yet).
    pub fn install_layout(
        &mut self,
        contacts: Vec<(u32, ContactState, ContactOut)>,
        ordered: usize,
    ) -> Result<(), String> {
        assert!(self.state.is_empty(), "contacts installed over contacts");
        for (k, state, out) in contacts {
            match self.contact.get(k as usize) {
                Some(&NO_CONTACT) => {}
                _ => return Err(format!("candidate {k} given two contacts, or none such")),
            }
            self.open(k);
            let c = self.state.len() - 1;
            (self.state[c], self.out[c]) = (state, out);
        }
        let increasing = self.owner[..ordered.min(self.owner.len())]
            .windows(2)
            .all(|p| p[0] < p[1]);
        if ordered > self.owner.len() || !increasing {
            return Err(format!(
                "the first {ordered} of {} contacts are not in candidate order",
                self.owner.len()
            ));
        }
        self.ordered = ordered;
        self.index_block_starts();
        Ok(())
    }

    /// Replaces the candidates by `pairs` (`(i, j)`, `i < j`, sorted, from the broad phase).
    /// A pair that persists and touches keeps its contact; every other contact is handed to
    /// `close` with its spheres (to book what it dissipated and stored). `key` orients each
    /// pair.
    pub fn rebuild(
        &mut self,
        pairs: Vec<(u32, u32)>,
        key: &[u64],
        mut close: impl FnMut(&ContactState, (u32, u32)),
    ) {
        let old_ab = std::mem::replace(&mut self.ab, pairs);
        let old_contact = std::mem::replace(&mut self.contact, vec![NO_CONTACT; self.ab.len()]);
        // Where each old contact goes: the carried ones to 0, 1, ... in the new candidate
        // order, the others after them; then one permutation in place (no second copy).
        let n_old = self.state.len();
        let mut goes_to = vec![NO_CONTACT; n_old];
        let mut carried = 0u32;
        let sorted = |(a, b): (u32, u32)| (a.min(b), a.max(b));
        let mut o = 0;
        for (k, &pair) in self.ab.iter().enumerate() {
            while o < old_ab.len() && sorted(old_ab[o]) < pair {
                o += 1;
            }
            if o < old_ab.len() && sorted(old_ab[o]) == pair {
                let c = old_contact[o];
                if c != NO_CONTACT && self.state[c as usize].touching() {
                    self.contact[k] = carried;
                    self.owner[c as usize] = k as u32;
                    goes_to[c as usize] = carried;
                    carried += 1;
                }
                o += 1;
            }
        }
        drop(old_contact);
        let mut next = carried;
        for (c, g) in goes_to.iter_mut().enumerate() {
            if *g == NO_CONTACT {
                // Not carried, so its owner is still the old candidate's index.
                close(&self.state[c], old_ab[self.owner[c] as usize]);
                *g = next;
                next += 1;
            }
        }
        drop(old_ab);
        // `permute` takes, for each new place, the old item that goes there.
        let mut order = vec![0u32; n_old];
        for (c, &g) in goes_to.iter().enumerate() {
            order[g as usize] = c as u32;
        }
        drop(goes_to);
        let m = carried as usize;
        permute(&mut self.state, &order);
        permute(&mut self.out, &order);
        permute(&mut self.owner, &order);
        self.state.truncate(m);
        self.out.truncate(m);
        self.owner.truncate(m);
        self.ab
            .par_iter_mut()
            .with_min_len(piece(CANDIDATE_PIECE))
            .for_each(|(a, b)| {
                if key[*b as usize] < key[*a as usize] {
                    std::mem::swap(a, b);
                }
            });
        self.index_blocks();
    }

    /// Keeps the candidates whose spheres both stay (`keep`), their spheres renumbered by
    /// `new_sphere`; the contacts of the others go to `close` with their spheres.
    pub fn retain(
        &mut self,
        keep: &[bool],
        new_sphere: &[u32],
        mut close: impl FnMut(&ContactState, (u32, u32)),
    ) {
        let keep_pair: Vec<bool> = self
            .ab
            .iter()
            .map(|&(a, b)| keep[a as usize] && keep[b as usize])
            .collect();
        let keep_contact: Vec<bool> = self.owner.iter().map(|&k| keep_pair[k as usize]).collect();
        for ((s, &k), _) in (self.state.iter().zip(&self.owner))
            .zip(&keep_contact)
            .filter(|(_, k)| !**k)
        {
            close(s, self.ab[k as usize]);
        }
        let (new_pair, new_contact) = (renumber(&keep_pair), renumber(&keep_contact));
        retain_by(&mut self.ab, &keep_pair);
        for (a, b) in &mut self.ab {
            (*a, *b) = (new_sphere[*a as usize], new_sphere[*b as usize]);
        }
        retain_by(&mut self.contact, &keep_pair);
        for c in &mut self.contact {
            if *c != NO_CONTACT {
                *c = new_contact[*c as usize];
            }
        }
        retain_by(&mut self.state, &keep_contact);
        retain_by(&mut self.out, &keep_contact);
        retain_by(&mut self.owner, &keep_contact);
        for k in &mut self.owner {
            *k = new_pair[*k as usize];
        }
        self.index_blocks();
    }

    /// Renumbers the spheres (`new_sphere[old]`) and sorts the candidates again.
    pub fn renumber_spheres(&mut self, new_sphere: &[u32]) {
        for (a, b) in &mut self.ab {
            (*a, *b) = (new_sphere[*a as usize], new_sphere[*b as usize]);
        }
        let ab = &self.ab;
        let mut order: Vec<u32> = (0..ab.len() as u32).collect();
        order.sort_unstable_by_key(|&k| {
            let (a, b) = ab[k as usize];
            (a.min(b), a.max(b))
        });
        permute(&mut self.ab, &order);
        permute(&mut self.contact, &order);
        let new_pair = inverse(&order);
        for k in &mut self.owner {
            *k = new_pair[*k as usize];
        }
        self.index_blocks();
    }
}

#[cfg(test)]
mod tests;
