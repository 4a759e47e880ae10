//! The contact store of the kinds that keep a slot per candidate (sphere–wall, potential
//! particle pairs and walls; the sphere pairs keep state only where they touch, see
//! `world::pairs`): slots sorted by their key, each with its state and books, the outputs
//! the gather reads, and each body's entries.

use super::ContactOut;
use super::evaluate::Evaluated;
use super::gather::{Adjacency, Outputs, entry};
use super::id::{ContactId, Worst};
use super::law::ContactLaw;
use super::view::{ContactView, Partner};
use crate::dem::contact::linear::{ContactState, Dissipation};
use crate::dem::contact::slots::merge;
use crate::dem::energy::{ClosedContacts, EnergyReport};
use rayon::prelude::*;

/// One candidate's contact. For a pair, `a` and `b` are its two partners (`b` takes the
/// output's force); for a wall contact, `a` is the sphere or body and `b` the wall.
#[derive(Clone, Debug, Default)]
pub(crate) struct Slot<K, X> {
    pub a: u32,
    pub b: u32,
    /// The contact's identity across rebuilds (stable keys, not indices).
    pub key: K,
    pub state: ContactState,
    /// What this contact has dissipated, J.
    pub dissipated: Dissipation,
    /// Work a wall has done on the body, J (zero for a pair).
    pub work: f64,
    /// What a kind keeps besides (a potential contact's warm start).
    pub extra: X,
}

/// How a store's contacts read their law outside the step (energy, views, closing): the
/// run's law, whether they are wall contacts, and a contact's effective radius from its
/// partners `a`, `b`.
#[derive(Clone, Copy)]
pub(crate) struct StoreLaw<F> {
    pub law: ContactLaw,
    pub wall: bool,
    pub r_eff: F,
}

impl<F: Fn(u32, u32) -> f64> StoreLaw<F> {
    /// The energy a slot's springs hold, J.
    pub fn elastic<K, X>(&self, s: &Slot<K, X>) -> f64 {
        let r = (self.r_eff)(s.a, s.b);
        s.state.elastic_energy(&self.law, self.wall, r)
    }

    /// A slot's normal force, N.
    pub fn normal_force<K, X>(&self, s: &Slot<K, X>) -> f64 {
        let r = (self.r_eff)(s.a, s.b);
        s.state.normal_force(&self.law, self.wall, r)
    }
}

impl<K, X> Slot<K, X> {
    /// Adds an evaluation's books to the contact's.
    #[inline]
    pub fn book(&mut self, e: &Evaluated) {
        self.dissipated += e.dissipated;
        self.work += e.work;
    }
}

#[derive(Clone, Debug, Default)]
pub(crate) struct KeyedContacts<K, X = ()> {
    pub slots: Vec<Slot<K, X>>,
    pub out: Vec<ContactOut>,
    pub by_body: Adjacency,
}

impl<K: Ord + Copy + Default, X: Default> KeyedContacts<K, X> {
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Merges the new candidates `(key, a, b)`, sorted by key: a key that persists keeps its
    /// slot (state, books and output), a new one starts afresh, and a slot whose key is gone
    /// is booked into `closed`.
    pub fn rebuild(
        &mut self,
        cand: &[(K, u32, u32)],
        closed: &mut ClosedContacts,
        law: &StoreLaw<impl Fn(u32, u32) -> f64>,
    ) {
        merge(
            &mut self.slots,
            &mut self.out,
            cand.len(),
            |c| cand[c],
            |_, s| s.key,
            |key, a, b| Slot {
                a,
                b,
                key,
                ..Slot::default()
            },
            |s, a, b| (s.a, s.b) = (a, b),
            |s| closed.close(law.elastic(s), s.dissipated, s.work),
        );
    }
}

impl<K: Send, X: Send> KeyedContacts<K, X> {
    /// The one pass over the store, in parallel pieces of at least `min_len` slots:
    /// `contact` evaluates a slot into its output and returns its overlap ratio and a tally
    /// (`add` sums two); returns the largest ratio, named by `at` from the slot's index, and
    /// the tallies' sum, the same on any number of threads.
    pub fn pass<T: Send + Default>(
        &mut self,
        min_len: usize,
        at: fn(u32) -> ContactId,
        contact: impl Fn(&mut Slot<K, X>, &mut ContactOut) -> (f64, T) + Sync + Send,
        add: impl Fn(T, T) -> T + Sync + Send,
    ) -> (Worst, T) {
        (self.slots.par_iter_mut())
            .zip(self.out.par_iter_mut())
            .enumerate()
            .with_min_len(min_len)
            .map(|(k, (slot, out))| {
                let (ratio, tally) = contact(slot, out);
                let at = at(k as u32);
                (Worst { ratio, at }, tally)
            })
            .reduce(
                || (Worst::none(at(0)), T::default()),
                |a, b| (a.0.max(b.0), add(a.1, b.1)),
            )
    }
}

impl<K, X> KeyedContacts<K, X> {
    /// Each body's entries, in slot order; `body` maps a partner to its body. A pair's two
    /// partners take opposite forces; a wall contact's body takes the force as it is.
    pub fn index_bodies(&mut self, n_bodies: usize, pairs: bool, body: impl Fn(u32) -> u32) {
        let slots = &self.slots;
        self.by_body = Adjacency::build(
            n_bodies,
            slots.iter().enumerate().flat_map(|(s, c)| {
                let first = pairs.then(|| (body(c.a), entry(s, false)));
                let taker = if pairs { c.b } else { c.a };
                first.into_iter().chain([(body(taker), entry(s, true))])
            }),
        );
    }

    /// Every contact draws its properties again at its next touch (a new contact model).
    pub fn redraw_properties(&mut self) {
        for s in &mut self.slots {
            s.state.forget_props();
        }
    }

    /// Adds the contacts' springs and books to `r`, slot by slot.
    pub fn add_energy(&self, r: &mut EnergyReport, law: &StoreLaw<impl Fn(u32, u32) -> f64>) {
        for s in &self.slots {
            r.add_springs(law.elastic(s));
            r.add_books(s.dissipated, s.work);
        }
    }

    /// The touching contacts of a pair store; `who` maps a partner to its body and member.
    pub fn pair_views(
        &self,
        law: StoreLaw<impl Fn(u32, u32) -> f64>,
        who: impl Fn(u32) -> (usize, u32),
    ) -> impl Iterator<Item = ContactView> {
        self.touching().map(move |(s, out)| {
            let ((body_a, member_a), (index, member)) = (who(s.a), who(s.b));
            ContactView {
                body_a,
                member_a,
                other: Partner::Body { index, member },
                point: out.point,
                force_on_a: -out.force,
                overlap: s.state.overlap(),
                normal_force: law.normal_force(s),
            }
        })
    }

    /// The touching contacts of a wall store; `who` maps a sphere or body to its body and
    /// member.
    pub fn wall_views(
        &self,
        law: StoreLaw<impl Fn(u32, u32) -> f64>,
        who: impl Fn(u32) -> (usize, u32),
    ) -> impl Iterator<Item = ContactView> {
        self.touching().map(move |(s, out)| {
            let (body_a, member_a) = who(s.a);
            ContactView {
                body_a,
                member_a,
                other: Partner::Wall(s.b as usize),
                point: out.point,
                force_on_a: out.force,
                overlap: s.state.overlap(),
                normal_force: law.normal_force(s),
            }
        })
    }

    fn touching(&self) -> impl Iterator<Item = (&Slot<K, X>, &ContactOut)> {
        self.slots
            .iter()
            .zip(&self.out)
            .filter(|(s, _)| s.state.touching())
    }
}

impl<K, X> Outputs for KeyedContacts<K, X> {
    #[inline]
    fn output(&self, index: usize) -> &ContactOut {
        &self.out[index]
    }
}
