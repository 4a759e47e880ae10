//! The potential particles' contact pass: per slot, the geometry from the minimax solver
//! (warm-started from the slot's last point, cold on failure), then the one contact law.

use super::super::contact::detect;
use super::super::minimax::{Minimax, NotConverged, Start};
use super::super::wall_contact::detect_wall;
use super::counters::{PassCounters, SolveClock};
use super::{DetectionStats, PotentialModel, Warm, bound, posed};
use crate::dem::bodies::{Bodies, Spheres};
use crate::dem::contact::evaluate::{Partners, evaluate};
use crate::dem::contact::geometry::ContactGeometry;
use crate::dem::contact::id::Worst;
use crate::dem::contact::list::Slot;
use crate::dem::contact::{ContactId, ContactOut};
use crate::dem::params::Params;
use crate::dem::potential::PotentialGrain;
use crate::dem::split::{POTENTIAL_PIECE, piece};
use crate::dem::walls::Wall;

type PotentialSlot = Slot<(u32, u32), Option<Warm>>;

/// A detection's answer: the geometry when touching, and the minimax point when solved.
type Touch = (Option<ContactGeometry>, Option<Minimax>);

/// A slot's counters: the saved ones and the benchmark's.
#[derive(Clone, Copy, Default)]
pub(crate) struct Tally {
    stats: DetectionStats,
    counters: PassCounters,
}

impl Tally {
    fn add(self, o: Self) -> Self {
        Self {
            stats: self.stats.add(o.stats),
            counters: self.counters + o.counters,
        }
    }
}

impl PotentialModel {
    /// The candidate lists of the bounding spheres, rebuilt when a surface may have moved
    /// half the skin since the last build (the step's broad phase of the potential
    /// particles, timed apart from their contact pass).
    pub(crate) fn rebuild_if_due(&mut self, bodies: &Bodies, walls: &[Wall], params: &Params) {
        if self.needs_rebuild(bodies, walls) {
            let skin = self.skin_for(params.skin_fraction);
            self.rebuild(bodies, walls, skin, params.contact.stiffness());
        }
    }

    /// Detection and contact law over every candidate of the lists as they are (after
    /// [`Self::rebuild_if_due`]); returns the largest overlap over the smaller rounding
    /// radius and where it is.
    pub(crate) fn contact_pass(
        &mut self,
        bodies: &Bodies,
        walls: &[Wall],
        params: &Params,
    ) -> Worst {
        let (grains, clock) = (&self.grains, self.clock);
        let min_len = piece(POTENTIAL_PIECE);
        let (worst_p, tally_p) = self.pairs.pass(
            min_len,
            ContactId::PotentialPair,
            |slot, out| pair_contact(grains, bodies, params, clock, slot, out),
            Tally::add,
        );
        let (worst_w, tally_w) = self.walls.pass(
            min_len,
            ContactId::PotentialWall,
            |slot, out| wall_contact(grains, bodies, walls, params, clock, slot, out),
            Tally::add,
        );
        let tally = tally_p.add(tally_w);
        self.stats = self.stats.add(tally.stats);
        self.counters = self.counters + tally.counters;
        worst_p.max(worst_w)
    }
}

/// One pair: returns its overlap over the smaller rounding radius (0 apart) and the solver's
/// counters; `clock`: time the solve.
fn pair_contact(
    grains: &[PotentialGrain],
    b: &Bodies,
    p: &Params,
    clock: bool,
    slot: &mut PotentialSlot,
    out: &mut ContactOut,
) -> (f64, Tally) {
    let (ka, kb) = (slot.a as usize, slot.b as usize);
    let (pa, pb) = (posed(grains, b, ka), posed(grains, b, kb));
    let mut tally = Tally::default();
    tally.counters.slots = 1;
    let reach = bound(grains, b, ka) + bound(grains, b, kb);
    let touch = if (pb.center - pa.center).norm() >= reach {
        Ok(None)
    } else {
        let cold = Start {
            point: pa.center + (pb.center - pa.center) * (bound(grains, b, ka) / reach),
            lambda_a: None,
        };
        let warm = slot.extra.map(|w| Start {
            point: pa.center + pa.orientation * w.local,
            lambda_a: Some(w.lambda_a),
        });
        solve(&mut tally, clock, warm, cold, |s| {
            detect(&pa, &pb, s, p.potential_solver).map(|d| (d.touch, Some(d.minimax)))
        })
        .map(|(touch, m)| {
            let m = m.expect("a pair's detection has a minimax point");
            slot.extra = Some(Warm {
                local: pa.local(&m.point),
                lambda_a: m.lambda_a,
            });
            touch
        })
    };
    let Some(g) = settle(touch, slot, out, p.dt) else {
        return (0.0, tally);
    };
    let partners = Partners::Bodies {
        a: ka,
        b: kb,
        key_a: Spheres::key_of(slot.key.0, 0),
        key_b: Spheres::key_of(slot.key.1, 0),
    };
    // The linear law only: a job refuses Hertz–Mindlin for potential particles.
    let springs = p.contact.stiffness();
    let radius = pa.shape.r.min(pb.shape.r);
    let e = evaluate(
        p,
        b,
        &springs,
        &mut slot.state,
        out,
        &g,
        partners,
        radius,
        radius,
    );
    slot.book(&e);
    (e.ratio, tally)
}

/// One body against one wall, as [`pair_contact`].
fn wall_contact(
    grains: &[PotentialGrain],
    b: &Bodies,
    walls: &[Wall],
    p: &Params,
    clock: bool,
    slot: &mut PotentialSlot,
    out: &mut ContactOut,
) -> (f64, Tally) {
    let k = slot.a as usize;
    let wall = &walls[slot.b as usize];
    let posed = posed(grains, b, k);
    let bound = bound(grains, b, k);
    let mut tally = Tally::default();
    tally.counters.slots = 1;
    let warm = slot.extra.map(|w| Start {
        point: posed.center + posed.orientation * w.local,
        lambda_a: Some(w.lambda_a),
    });
    let cold = Start {
        point: posed.center,
        lambda_a: None,
    };
    let touch = solve(&mut tally, clock, warm, cold, |s| {
        // A cold start lets the face choose its own start point.
        let start = s.lambda_a.is_some().then_some(s);
        detect_wall(&posed, bound, wall, start, p.potential_solver).map(|d| (d.touch, d.minimax))
    })
    .map(|(touch, m)| {
        slot.extra = m.map(|m| Warm {
            local: posed.local(&m.point),
            lambda_a: m.lambda_a,
        });
        touch
    });
    let Some(g) = settle(touch, slot, out, p.dt) else {
        return (0.0, tally);
    };
    let partners = Partners::Wall {
        body: k,
        key: Spheres::key_of(slot.key.1, 0),
        index: slot.b,
        velocity: &wall.velocity,
    };
    let springs = p.contact.stiffness();
    let r = posed.shape.r;
    let e = evaluate(p, b, &springs, &mut slot.state, out, &g, partners, r, r);
    slot.book(&e);
    (e.ratio, tally)
}

/// The geometry of a touching contact; a contact found apart is released (its output
/// zeroed, what its spring held booked), and one left unresolved keeps the previous step's
/// force for this one (counted in the stats).
fn settle(
    touch: Result<Option<ContactGeometry>, ()>,
    slot: &mut PotentialSlot,
    out: &mut ContactOut,
    dt: f64,
) -> Option<ContactGeometry> {
    match touch {
        Ok(Some(g)) => Some(g),
        Ok(None) => {
            slot.dissipated += slot.state.release(out, dt);
            None
        }
        Err(()) => None,
    }
}

/// Runs `detect` from the warm start if any, then cold if that failed; counts both (a
/// detection that returns no minimax point, a wall out of reach, is no solve).
/// `Err(())` when both failed (the caller keeps the previous force).
fn solve(
    tally: &mut Tally,
    clock: bool,
    warm: Option<Start>,
    cold: Start,
    mut detect: impl FnMut(Start) -> Result<Touch, NotConverged>,
) -> Result<Touch, ()> {
    let clock = SolveClock::start(clock);
    let (stats, c) = (&mut tally.stats, &mut tally.counters);
    let mut solved = false;
    let mut found = Err(());
    for start in warm.into_iter().chain(std::iter::once(cold)) {
        stats.detections += 1;
        match detect(start) {
            Ok(v) => {
                let iterations = v.1.map_or(0, |m| m.iterations) as u64;
                stats.iterations += iterations;
                c.iterations += iterations;
                solved |= v.1.is_some();
                c.apart += (v.1.is_some() && v.0.is_none()) as u64;
                found = Ok(v);
                break;
            }
            Err(e) => {
                stats.failures += 1;
                stats.iterations += e.iterations as u64;
                c.iterations += e.iterations as u64;
                solved = true;
            }
        }
    }
    if found.is_err() {
        stats.unresolved += 1;
    }
    c.solves += solved as u64;
    c.solver_ns += clock.stop();
    found
}
