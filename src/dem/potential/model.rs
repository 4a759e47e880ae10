//! Potential particles as a shape model of the one world (docs/physics.md#the-potential-particle).
//!
//! A world of potential particles holds one of these beside its bodies: the grains (one
//! per template), their two contact stores (pairs and walls, `contact::list`, each slot
//! with its minimax warm start) and the broad phase of their bounding spheres. The world's
//! stages call it: its broad phase ([`PotentialModel::rebuild`], also from its contact pass
//! whenever a surface may have moved half the skin since the last build), its contact pass
//! (`pass`: geometry by the minimax solver, then the one contact law), and the one gather
//! and energy books read its stores as they read the sphere stores.

use super::grain::PotentialGrain;
use super::shape::Posed;
use crate::dem::bodies::Bodies;
use crate::dem::contact::law::ContactLaw;
use crate::dem::contact::linear::Stiffness;
use crate::dem::contact::list::KeyedContacts;
use crate::dem::contact::list::StoreLaw;
use crate::dem::contact::{ContactId, ContactView};
use crate::dem::energy::{ClosedContacts, EnergyReport};
use crate::dem::neighbors::{candidate_pairs, in_key_order};
use crate::dem::walls::Wall;
use nalgebra::{UnitQuaternion, Vector3};

mod counters;
mod pass;
mod saved;

pub use counters::PassCounters;

/// Counters of the contact detection since the world was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct DetectionStats {
    /// Minimax solves (particle pairs and faces).
    pub detections: u64,
    /// Interior-point iterations over all solves.
    pub iterations: u64,
    /// Solves that did not converge from their start (each was retried cold).
    pub failures: u64,
    /// Solves that failed cold as well: the contact kept its previous force for that step.
    pub unresolved: u64,
}

impl DetectionStats {
    fn add(self, o: Self) -> Self {
        Self {
            detections: self.detections + o.detections,
            iterations: self.iterations + o.iterations,
            failures: self.failures + o.failures,
            unresolved: self.unresolved + o.unresolved,
        }
    }
}

/// Warm start: the last minimax point in the first body's frame, and its multiplier.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Warm {
    local: Vector3<f64>,
    lambda_a: f64,
}

/// A store of potential contacts: keyed by body uids (pairs) or `(wall, uid)` (walls),
/// each with its warm start.
type Store = KeyedContacts<(u32, u32), Option<Warm>>;

#[derive(Clone)]
pub struct PotentialModel {
    /// One grain per template of the world.
    grains: Vec<PotentialGrain>,
    pub(crate) pairs: Store,
    pub(crate) walls: Store,
    built: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
    built_walls: Vec<Vector3<f64>>,
    skin: f64,
    stale: bool,
    stats: DetectionStats,
    /// The benchmark's counters since the last reset (not saved).
    counters: PassCounters,
    /// Time each solve (`PassCounters::solver_ns`).
    clock: bool,
    /// Energy of slots dropped from the lists.
    closed: ClosedContacts,
}

impl PotentialModel {
    pub fn new(grains: Vec<PotentialGrain>) -> Self {
        Self {
            grains,
            pairs: Store::default(),
            walls: Store::default(),
            built: Vec::new(),
            built_walls: Vec::new(),
            skin: 0.0,
            stale: true,
            stats: DetectionStats::default(),
            counters: PassCounters::default(),
            clock: false,
            closed: ClosedContacts::default(),
        }
    }

    pub fn grains(&self) -> &[PotentialGrain] {
        &self.grains
    }

    pub fn stats(&self) -> DetectionStats {
        self.stats
    }

    pub fn counters(&self) -> PassCounters {
        self.counters
    }

    pub fn reset_counters(&mut self) {
        self.counters = PassCounters::default();
    }

    /// Times each solve from now on (or no longer).
    pub fn set_clock(&mut self, on: bool) {
        self.clock = on;
    }

    /// The broad phase's skin for a world whose skin is `fraction` of the smallest radius:
    /// that fraction of the (first) grain's rounding radius.
    pub fn skin_for(&self, fraction: f64) -> f64 {
        fraction * self.grains[0].shape.r
    }

    /// Contact properties are drawn again at next touch (a new contact model).
    pub fn redraw_properties(&mut self) {
        self.pairs.redraw_properties();
        self.walls.redraw_properties();
    }

    /// Largest displacement of any surface point since the last build (translation plus
    /// the bounding radius times the rotation angle).
    fn moved(&self, bodies: &Bodies) -> f64 {
        (0..bodies.len())
            .map(|k| {
                let (x0, q0) = self.built[k];
                let turn = (bodies.orientation[k] * q0.inverse()).angle();
                (bodies.position[k] - x0).norm() + turn * bound(&self.grains, bodies, k)
            })
            .fold(0.0, f64::max)
    }

    fn needs_rebuild(&self, bodies: &Bodies, walls: &[Wall]) -> bool {
        if self.stale || self.built.len() != bodies.len() || self.built_walls.len() != walls.len() {
            return true;
        }
        let moved = self.moved(bodies);
        let wall_shift = walls
            .iter()
            .zip(&self.built_walls)
            .map(|(w, p0)| w.support_shift(&(w.position - p0)))
            .fold(0.0, f64::max);
        2.0 * moved >= self.skin || moved + wall_shift >= self.skin
    }

    /// Rebuilds the candidate lists (bounding spheres within `skin`), keeping each persisting
    /// pair's state by its key (body uids).
    /// `k`: the contact model's springs (a dropped contact's energy is booked).
    pub fn rebuild(&mut self, bodies: &Bodies, walls: &[Wall], skin: f64, k: Stiffness) {
        self.counters.rebuilds += 1;
        self.skin = skin;
        let n = bodies.len();
        let radius: Vec<f64> = (0..n).map(|k| bound(&self.grains, bodies, k)).collect();
        let ids: Vec<u32> = (0..n as u32).collect();
        let uid = |k: u32| bodies.uid[k as usize];
        let pairs: Vec<_> = in_key_order(
            candidate_pairs(&bodies.position, &radius, &ids, skin),
            &bodies.uid,
        )
        .into_iter()
        .map(|(a, b)| ((uid(a), uid(b)), a, b))
        .collect();
        self.pairs
            .rebuild(&pairs, &mut self.closed, &linear(k, false));

        let mut wall_cand = Vec::new();
        for (w, wall) in walls.iter().enumerate() {
            if !wall.active {
                continue;
            }
            for (k, r) in radius.iter().enumerate() {
                if wall.support_distance(&bodies.position[k]) < r + skin {
                    wall_cand.push(((w as u32, bodies.uid[k]), k as u32, w as u32));
                }
            }
        }
        wall_cand.sort_unstable_by_key(|c| c.0);
        self.walls
            .rebuild(&wall_cand, &mut self.closed, &linear(k, true));

        self.index_bodies(n);
        self.built = (0..n)
            .map(|k| (bodies.position[k], bodies.orientation[k]))
            .collect();
        self.built_walls = walls.iter().map(|w| w.position).collect();
        self.stale = false;
    }

    /// Each body's pair and wall slots, in slot order (the gather order).
    fn index_bodies(&mut self, n: usize) {
        self.pairs.index_bodies(n, true, |k| k);
        self.walls.index_bodies(n, false, |k| k);
    }

    /// Adds the live and closed contacts' energy to `r` (before the world's ledger completes it).
    pub fn add_energy(&self, r: &mut EnergyReport, k: Stiffness) {
        self.pairs.add_energy(r, &linear(k, false));
        self.walls.add_energy(r, &linear(k, true));
        self.closed.add_to(r);
    }

    /// Touching contacts (pairs, then walls); a potential particle has no members: `member_a`
    /// and `member` are 0.
    pub fn views(&self, k: Stiffness) -> impl Iterator<Item = ContactView> + '_ {
        let body = |k: u32| (k as usize, 0);
        let (pairs, walls) = (linear(k, false), linear(k, true));
        (self.pairs.pair_views(pairs, body)).chain(self.walls.wall_views(walls, body))
    }

    /// Names a potential contact of an overlap report.
    pub fn describe(&self, id: ContactId, bodies: &Bodies, walls: &[Wall]) -> String {
        match id {
            ContactId::PotentialWall(s) => {
                let s = &self.walls.slots[s as usize];
                format!(
                    "the contact of potential particle uid {} with wall `{}`",
                    bodies.uid[s.a as usize], walls[s.b as usize].name
                )
            }
            ContactId::PotentialPair(s) => {
                let s = &self.pairs.slots[s as usize];
                format!(
                    "the contact of potential particles uid {} and {}",
                    bodies.uid[s.a as usize], bodies.uid[s.b as usize]
                )
            }
            other => format!("{other:?}"),
        }
    }

    pub fn candidate_count(&self) -> usize {
        self.pairs.len()
    }
}

/// The bounding radius of body `k`'s grain.
/// A store's law outside the step: potential particles follow the linear law alone (a job
/// refuses Hertz–Mindlin for them), which reads no effective radius.
fn linear(k: Stiffness, wall: bool) -> StoreLaw<impl Fn(u32, u32) -> f64> {
    StoreLaw {
        law: ContactLaw::Linear(k),
        wall,
        r_eff: |_, _| f64::NAN,
    }
}

fn bound(grains: &[PotentialGrain], bodies: &Bodies, k: usize) -> f64 {
    grains[bodies.template[k] as usize].mass.bounding_radius
}

/// Body `k`'s grain at its pose.
fn posed<'a>(grains: &'a [PotentialGrain], bodies: &Bodies, k: usize) -> Posed<'a> {
    Posed {
        shape: &grains[bodies.template[k] as usize].shape,
        center: bodies.position[k],
        orientation: bodies.orientation[k],
    }
}
