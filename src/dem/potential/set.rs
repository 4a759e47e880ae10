//! The potential-particle contact set: the one seam between `World` and this model.
//!
//! `World` keeps doing what it does for every body (poses, gather, integration, walls'
//! motion, energy checks); when its bodies are potential particles it holds one of these
//! instead of building sphere pairs, and
//!
//! 1. calls [`PotentialSet::rebuild`] whenever it rebuilds its own lists, and
//!    [`PotentialSet::forces`] once per step (which rebuilds by itself when a body's surface
//!    may have moved half the skin since the last build);
//! 2. adds [`PotentialSet::gathered`] to each body's force and torque in its gather, in slot
//!    order (deterministic, as the sphere pairs);
//! 3. adds the set's energy books and contact views to its own.
//!
//! A clump world holds no set: its step does no extra work but one `Option` test per body.

use super::contact::{PairGeometry, detect};
use super::grain::PotentialGrain;
use super::minimax::{Minimax, NotConverged, Start};
use super::shape::Posed;
use super::wall_contact::detect_wall;
use crate::dem::bodies::{Bodies, Spheres};
use crate::dem::contact_law::{ContactState, Dissipation, Stiffness};
use crate::dem::energy::{ClosedContacts, EnergyReport};
use crate::dem::material::{pair_identity, wall_identity};
use crate::dem::neighbors::{candidate_pairs, in_key_order};
use crate::dem::slots::merge;
use crate::dem::split::{POTENTIAL_PIECE, piece};
use crate::dem::walls::Wall;
use crate::dem::world::{ContactView, Params, Partner};
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

mod saved;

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

#[derive(Clone, Copy, Debug, Default)]
struct SlotOut {
    /// Force on the second partner (the body, for a wall), N.
    force: Vector3<f64>,
    point: Vector3<f64>,
}

/// Warm start: the last minimax point in the first body's frame, and its multiplier.
#[derive(Clone, Copy, Debug)]
struct Warm {
    local: Vector3<f64>,
    lambda_a: f64,
}

#[derive(Clone, Debug, Default)]
struct PairSlot {
    a: u32,
    b: u32,
    key: (u32, u32),
    state: ContactState,
    dissipated: Dissipation,
    warm: Option<Warm>,
}

#[derive(Clone, Debug, Default)]
struct WallSlot {
    body: u32,
    wall: u32,
    key: (u32, u32),
    state: ContactState,
    dissipated: Dissipation,
    warm: Option<Warm>,
    work: f64,
}

#[derive(Clone)]
pub struct PotentialSet {
    /// One grain per template of the world.
    grains: Vec<PotentialGrain>,
    pairs: Vec<PairSlot>,
    pair_out: Vec<SlotOut>,
    walls: Vec<WallSlot>,
    wall_out: Vec<SlotOut>,
    /// For body `k`: pair entries `(slot << 1) | (1 if k is the second partner)`.
    body_pairs: (Vec<u32>, Vec<u32>),
    body_walls: (Vec<u32>, Vec<u32>),
    built: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
    built_walls: Vec<Vector3<f64>>,
    skin: f64,
    stale: bool,
    stats: DetectionStats,
    /// Energy of slots dropped from the lists.
    closed: ClosedContacts,
}

/// `u64::MAX / 2 + k` codes wall slot `k` in the overlap report.
const WALL_CODE: u64 = u64::MAX / 2;

impl PotentialSet {
    pub fn new(grains: Vec<PotentialGrain>) -> Self {
        Self {
            grains,
            pairs: Vec::new(),
            pair_out: Vec::new(),
            walls: Vec::new(),
            wall_out: Vec::new(),
            body_pairs: (vec![0], Vec::new()),
            body_walls: (vec![0], Vec::new()),
            built: Vec::new(),
            built_walls: Vec::new(),
            skin: 0.0,
            stale: true,
            stats: DetectionStats::default(),
            closed: ClosedContacts::default(),
        }
    }

    pub fn grains(&self) -> &[PotentialGrain] {
        &self.grains
    }

    pub fn stats(&self) -> DetectionStats {
        self.stats
    }

    /// Contact properties are drawn again at next touch (a new contact model).
    pub fn redraw_properties(&mut self) {
        for s in &mut self.pairs {
            s.state.forget_props();
        }
        for s in &mut self.walls {
            s.state.forget_props();
        }
    }

    fn bound(&self, bodies: &Bodies, k: usize) -> f64 {
        self.grains[bodies.template[k] as usize]
            .mass
            .bounding_radius
    }

    fn posed<'a>(&'a self, bodies: &Bodies, k: usize) -> Posed<'a> {
        Posed {
            shape: &self.grains[bodies.template[k] as usize].shape,
            center: bodies.position[k],
            orientation: bodies.orientation[k],
        }
    }

    /// Largest displacement of any surface point since the last build (translation plus
    /// the bounding radius times the rotation angle).
    fn moved(&self, bodies: &Bodies) -> f64 {
        (0..bodies.len())
            .map(|k| {
                let (x0, q0) = self.built[k];
                let turn = (bodies.orientation[k] * q0.inverse()).angle();
                (bodies.position[k] - x0).norm() + turn * self.bound(bodies, k)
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
        self.skin = skin;
        let n = bodies.len();
        let radius: Vec<f64> = (0..n).map(|k| self.bound(bodies, k)).collect();
        let ids: Vec<u32> = (0..n as u32).collect();
        let cand = in_key_order(
            candidate_pairs(&bodies.position, &radius, &ids, skin),
            &bodies.uid,
        );
        let uid = |k: u32| bodies.uid[k as usize];
        let closed = &mut self.closed;
        merge(
            &mut self.pairs,
            &mut self.pair_out,
            cand.len(),
            |k| {
                let (a, b) = cand[k];
                ((uid(a), uid(b)), a, b)
            },
            |_, s| s.key,
            |key, a, b| PairSlot {
                a,
                b,
                key,
                ..PairSlot::default()
            },
            |s, a, b| (s.a, s.b) = (a, b),
            |s| closed.close(&s.state, k, s.dissipated, 0.0),
        );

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
        merge(
            &mut self.walls,
            &mut self.wall_out,
            wall_cand.len(),
            |k| wall_cand[k],
            |_, s| s.key,
            |key, body, wall| WallSlot {
                body,
                wall,
                key,
                ..WallSlot::default()
            },
            |s, body, _| s.body = body,
            |s| closed.close(&s.state, k, s.dissipated, s.work),
        );

        self.build_adjacency(n);
        self.built = (0..n)
            .map(|k| (bodies.position[k], bodies.orientation[k]))
            .collect();
        self.built_walls = walls.iter().map(|w| w.position).collect();
        self.stale = false;
    }

    /// Each body's pair and wall slots, in slot order (the gather order).
    fn build_adjacency(&mut self, n: usize) {
        self.body_pairs = crate::dem::rows::csr(
            n,
            self.pairs
                .iter()
                .enumerate()
                .flat_map(|(s, p)| [(p.a, (s as u32) << 1), (p.b, ((s as u32) << 1) | 1)]),
        );
        self.body_walls = crate::dem::rows::csr(
            n,
            self.walls
                .iter()
                .enumerate()
                .map(|(s, w)| (w.body, s as u32)),
        );
    }

    /// Detection and contact law over every candidate; returns the largest overlap over the
    /// smaller rounding radius and its code (for [`Self::describe`]).
    pub fn forces(
        &mut self,
        bodies: &Bodies,
        walls: &[Wall],
        params: &Params,
        skin: f64,
    ) -> (f64, u64) {
        if self.needs_rebuild(bodies, walls) {
            self.rebuild(bodies, walls, skin, params.contact.stiffness());
        }
        let dt = params.dt;
        let mut pairs = std::mem::take(&mut self.pairs);
        let mut pair_out = std::mem::take(&mut self.pair_out);
        let mut wall_slots = std::mem::take(&mut self.walls);
        let mut wall_out = std::mem::take(&mut self.wall_out);
        let this = &*self;
        let (worst_p, stats_p) = pairs
            .par_iter_mut()
            .zip(pair_out.par_iter_mut())
            .enumerate()
            .with_min_len(piece(POTENTIAL_PIECE))
            .map(|(s, (slot, out))| {
                let r = this.pair_force(bodies, params, slot, out, dt);
                ((r.0, s as u64), r.1)
            })
            .reduce(
                || ((0.0, 0), DetectionStats::default()),
                |a, b| (max_ratio(a.0, b.0), a.1.add(b.1)),
            );
        let (worst_w, stats_w) = wall_slots
            .par_iter_mut()
            .zip(wall_out.par_iter_mut())
            .enumerate()
            .with_min_len(piece(POTENTIAL_PIECE))
            .map(|(s, (slot, out))| {
                let r = this.wall_force(bodies, walls, params, slot, out, dt);
                ((r.0, WALL_CODE + s as u64), r.1)
            })
            .reduce(
                || ((0.0, WALL_CODE), DetectionStats::default()),
                |a, b| (max_ratio(a.0, b.0), a.1.add(b.1)),
            );
        self.pairs = pairs;
        self.pair_out = pair_out;
        self.walls = wall_slots;
        self.wall_out = wall_out;
        self.stats = self.stats.add(stats_p).add(stats_w);
        max_ratio(worst_p, worst_w)
    }

    fn pair_force(
        &self,
        b: &Bodies,
        p: &Params,
        slot: &mut PairSlot,
        out: &mut SlotOut,
        dt: f64,
    ) -> (f64, DetectionStats) {
        let (ka, kb) = (slot.a as usize, slot.b as usize);
        let (pa, pb) = (self.posed(b, ka), self.posed(b, kb));
        let mut stats = DetectionStats::default();
        let reach = self.bound(b, ka) + self.bound(b, kb);
        let touch = if (pb.center - pa.center).norm() >= reach {
            Ok(None)
        } else {
            let cold = Start {
                point: pa.center + (pb.center - pa.center) * (self.bound(b, ka) / reach),
                lambda_a: None,
            };
            let warm = slot.warm.map(|w| Start {
                point: pa.center + pa.orientation * w.local,
                lambda_a: Some(w.lambda_a),
            });
            solve(&mut stats, warm, cold, |s| {
                detect(&pa, &pb, s).map(|d| (d, d.minimax))
            })
            .map(|(d, m)| {
                slot.warm = Some(Warm {
                    local: pa.local(&m.point),
                    lambda_a: m.lambda_a,
                });
                d.touch
            })
        };
        let geometry = match touch {
            Ok(Some(g)) => g,
            Ok(None) => {
                slot.dissipated += slot.state.release(out, dt);
                return (0.0, stats);
            }
            // Unresolved (counted): the previous step's force stands for this one.
            Err(()) => return (0.0, stats),
        };
        if !slot.state.has_props() {
            let m_eff = b.mass[ka] * b.mass[kb] / (b.mass[ka] + b.mass[kb]);
            let (kya, kyb) = (
                Spheres::key_of(slot.key.0, 0),
                Spheres::key_of(slot.key.1, 0),
            );
            slot.state.props = p
                .contact
                .draw(p.seed, pair_identity(kya, kyb), false, m_eff);
        }
        let PairGeometry {
            normal: n,
            overlap,
            point,
        } = geometry;
        let (wa, wb) = (b.angular_velocity[ka], b.angular_velocity[kb]);
        let va = b.velocity[ka] + wa.cross(&(point - b.position[ka]));
        let vb = b.velocity[kb] + wb.cross(&(point - b.position[kb]));
        let spin = 0.5 * (wa + wb).dot(&n);
        let law = slot
            .state
            .evaluate(p.contact.stiffness(), n, overlap, vb - va, spin, dt);
        slot.dissipated += law.dissipated;
        *out = SlotOut {
            force: law.force,
            point,
        };
        let r_min = pa.shape.r.min(pb.shape.r);
        (overlap / r_min, stats)
    }

    fn wall_force(
        &self,
        b: &Bodies,
        walls: &[Wall],
        p: &Params,
        slot: &mut WallSlot,
        out: &mut SlotOut,
        dt: f64,
    ) -> (f64, DetectionStats) {
        let k = slot.body as usize;
        let wall = &walls[slot.wall as usize];
        let posed = self.posed(b, k);
        let bound = self.bound(b, k);
        let mut stats = DetectionStats::default();
        let warm = slot.warm.map(|w| Start {
            point: posed.center + posed.orientation * w.local,
            lambda_a: Some(w.lambda_a),
        });
        let cold = Start {
            point: posed.center,
            lambda_a: None,
        };
        let touch = solve(&mut stats, warm, cold, |s| {
            // A cold start lets the face choose its own start point.
            let start = s.lambda_a.is_some().then_some(s);
            detect_wall(&posed, bound, wall, start).map(|d| (d.touch, d.minimax))
        })
        .map(|(touch, m): (Option<PairGeometry>, Option<Minimax>)| {
            slot.warm = m.map(|m| Warm {
                local: posed.local(&m.point),
                lambda_a: m.lambda_a,
            });
            touch
        });
        let g = match touch {
            Ok(Some(g)) => g,
            Ok(None) => {
                slot.dissipated += slot.state.release(out, dt);
                return (0.0, stats);
            }
            Err(()) => return (0.0, stats),
        };
        if !slot.state.has_props() {
            let key = Spheres::key_of(slot.key.1, 0);
            slot.state.props =
                p.contact
                    .draw(p.seed, wall_identity(key, slot.wall), true, b.mass[k]);
        }
        let w = b.angular_velocity[k];
        let v = b.velocity[k] + w.cross(&(g.point - b.position[k]));
        let law = slot.state.evaluate(
            p.contact.stiffness(),
            g.normal,
            g.overlap,
            v - wall.velocity,
            w.dot(&g.normal) * 0.5,
            dt,
        );
        slot.dissipated += law.dissipated;
        slot.work += law.force.dot(&wall.velocity) * dt;
        *out = SlotOut {
            force: law.force,
            point: g.point,
        };
        (g.overlap / posed.shape.r, stats)
    }

    /// Contact force and torque (about `x`) on body `k`, summed in slot order.
    #[inline]
    pub fn gathered(&self, k: usize, x: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
        let (start, entries) = &self.body_pairs;
        for &e in &entries[start[k] as usize..start[k + 1] as usize] {
            let out = &self.pair_out[(e >> 1) as usize];
            let fc = if e & 1 == 1 { out.force } else { -out.force };
            f += fc;
            t += (out.point - x).cross(&fc);
        }
        let (start, entries) = &self.body_walls;
        for &e in &entries[start[k] as usize..start[k + 1] as usize] {
            let out = &self.wall_out[e as usize];
            f += out.force;
            t += (out.point - x).cross(&out.force);
        }
        (f, t)
    }

    /// Adds the live and closed contacts' energy to `r` (before the world's ledger completes it).
    pub fn add_energy(&self, r: &mut EnergyReport, k: Stiffness) {
        for s in &self.pairs {
            r.add_springs(&s.state, k);
            r.add_books(s.dissipated, 0.0);
        }
        for s in &self.walls {
            r.add_springs(&s.state, k);
            r.add_books(s.dissipated, s.work);
        }
        self.closed.add_to(r);
    }

    /// Touching contacts (pairs, then walls); a potential particle has no members: `member_a`
    /// and `member` are 0.
    pub fn views(&self, k: Stiffness) -> impl Iterator<Item = ContactView> + '_ {
        let pairs = self
            .pairs
            .iter()
            .zip(&self.pair_out)
            .filter(|(s, _)| s.state.touching())
            .map(move |(s, out)| ContactView {
                body_a: s.a as usize,
                member_a: 0,
                other: Partner::Body {
                    index: s.b as usize,
                    member: 0,
                },
                point: out.point,
                force_on_a: -out.force,
                overlap: s.state.overlap(),
                normal_force: s.state.normal_force(k),
            });
        let walls = self
            .walls
            .iter()
            .zip(&self.wall_out)
            .filter(|(s, _)| s.state.touching())
            .map(move |(s, out)| ContactView {
                body_a: s.body as usize,
                member_a: 0,
                other: Partner::Wall(s.wall as usize),
                point: out.point,
                force_on_a: out.force,
                overlap: s.state.overlap(),
                normal_force: s.state.normal_force(k),
            });
        pairs.chain(walls)
    }

    /// Names the contact of an overlap report's code.
    pub fn describe(&self, code: u64, bodies: &Bodies, walls: &[Wall]) -> String {
        if code >= WALL_CODE {
            let s = &self.walls[(code - WALL_CODE) as usize];
            format!(
                "the contact of potential particle uid {} with wall `{}`",
                bodies.uid[s.body as usize], walls[s.wall as usize].name
            )
        } else {
            let s = &self.pairs[code as usize];
            format!(
                "the contact of potential particles uid {} and {}",
                bodies.uid[s.a as usize], bodies.uid[s.b as usize]
            )
        }
    }

    pub fn candidate_count(&self) -> usize {
        self.pairs.len()
    }
}

/// Runs `detect` from the warm start if any, then cold if that failed; counts both.
/// `Err(())` when both failed (the caller keeps the previous force).
fn solve<T>(
    stats: &mut DetectionStats,
    warm: Option<Start>,
    cold: Start,
    mut detect: impl FnMut(Start) -> Result<T, NotConverged>,
) -> Result<T, ()>
where
    T: Iterations,
{
    for start in warm.into_iter().chain(std::iter::once(cold)) {
        stats.detections += 1;
        match detect(start) {
            Ok(v) => {
                stats.iterations += v.iterations() as u64;
                return Ok(v);
            }
            Err(e) => {
                stats.failures += 1;
                stats.iterations += e.iterations as u64;
            }
        }
    }
    stats.unresolved += 1;
    Err(())
}

trait Iterations {
    fn iterations(&self) -> u32;
}

impl Iterations for (super::contact::Detection, Minimax) {
    fn iterations(&self) -> u32 {
        self.1.iterations
    }
}

impl Iterations for (Option<PairGeometry>, Option<Minimax>) {
    fn iterations(&self) -> u32 {
        self.1.map_or(0, |m| m.iterations)
    }
}

fn max_ratio(a: (f64, u64), b: (f64, u64)) -> (f64, u64) {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}
