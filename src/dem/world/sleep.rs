//! Sleeping bodies (model no more than the scene needs): a body that has been calm for
//! `calm_steps`, with every body it touches calm as long (or asleep) and no moving wall
//! touching it, is frozen. A frozen body is not integrated, and a contact between two
//! frozen bodies is not evaluated (its spring and force stay as they were); a contact with
//! an awake body is evaluated as against a fixed wall. It wakes at once when a moving body
//! (faster than `WAKE_SPEED_FACTOR` times the calm speed) or a moving wall touches it; any
//! change to the walls, the gravity or the contact model wakes every body.
//!
//! Deterministic for any thread count: each decision reads only per-body and per-slot data,
//! and wake requests are flags whose final set does not depend on the order they are set in.

use super::World;
pub use crate::dem::params::{SleepRule, is_calm};
use crate::dem::split::{SLEEP_PIECE, piece};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Steps between two passes that put calm bodies to sleep (waking is immediate).
pub const SLEEP_PASS_INTERVAL: u64 = 10;

/// Counters of the sleeping bodies over the steps so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SleepStats {
    /// Sum over the steps of the bodies asleep, and of all bodies.
    pub asleep_body_steps: u64,
    pub body_steps: u64,
    /// Bodies put to sleep and woken, in all.
    pub fell_asleep: u64,
    pub woken: u64,
    /// Bodies asleep now.
    pub asleep_now: usize,
}

impl SleepStats {
    /// Share of the body-steps that were asleep.
    pub fn asleep_fraction(&self) -> f64 {
        if self.body_steps == 0 {
            0.0
        } else {
            self.asleep_body_steps as f64 / self.body_steps as f64
        }
    }
}

/// Wake requests, one flag per body.
#[derive(Debug, Default)]
pub(super) struct WakeFlags(Vec<AtomicBool>);

impl Clone for WakeFlags {
    /// Requests never outlive a step: a clone starts with none.
    fn clone(&self) -> Self {
        let mut w = Self::default();
        w.resize(self.0.len());
        w
    }
}

impl WakeFlags {
    pub fn resize(&mut self, n: usize) {
        if self.0.len() != n {
            self.0 = (0..n).map(|_| AtomicBool::new(false)).collect();
        }
    }

    #[inline]
    pub fn request(&self, k: usize) {
        self.0[k].store(true, Ordering::Relaxed);
    }

    /// Whether body `k` was asked to wake; clears the request.
    #[inline]
    pub fn take(&self, k: usize) -> bool {
        self.0[k].swap(false, Ordering::Relaxed)
    }
}

impl World {
    /// Wakes every body (the walls, gravity or contact model changed under them).
    pub fn wake_all(&mut self) {
        let b = &mut self.bodies;
        for k in 0..b.len() {
            if b.asleep[k] {
                b.asleep[k] = false;
                b.calm_steps[k] = 1;
                self.sleep_stats.woken += 1;
            }
        }
    }

    /// Counters of the sleeping bodies so far.
    pub fn sleep_stats(&self) -> SleepStats {
        SleepStats {
            asleep_now: self.bodies.asleep.iter().filter(|&&a| a).count(),
            ..self.sleep_stats
        }
    }

    /// Books this step's sleeping bodies and, every [`SLEEP_PASS_INTERVAL`] steps, puts to
    /// sleep the calm bodies whose touching partners are calm (or asleep) too.
    pub(super) fn sleep_pass(&mut self) {
        let Some(rule) = self.params.sleep else {
            return;
        };
        let b = &self.bodies;
        let asleep = b.asleep.iter().filter(|&&a| a).count();
        self.sleep_stats.asleep_body_steps += asleep as u64;
        self.sleep_stats.body_steps += b.len() as u64;
        if !self.step.is_multiple_of(SLEEP_PASS_INTERVAL) {
            return;
        }
        let (pairs, spheres, walls) = (&self.pairs, &self.spheres, &self.walls);
        let (adj_p, adj_w, slots) = (
            &self.pairs.by_body,
            &self.sphere_walls.by_body,
            &self.sphere_walls.slots,
        );
        let settled = |k: usize| b.asleep[k] || b.calm_steps[k] >= rule.calm_steps;
        let falling: Vec<usize> = (0..b.len())
            .into_par_iter()
            .with_min_len(piece(SLEEP_PIECE))
            .filter(|&k| {
                if b.asleep[k] || b.calm_steps[k] < rule.calm_steps {
                    return false;
                }
                let partners_settled = adj_p.of(k).iter().all(|&e| {
                    let (a, b) = pairs.ab[(e >> 1) as usize];
                    let other = if e & 1 == 1 { a } else { b };
                    let touching = pairs
                        .state_of((e >> 1) as usize)
                        .is_some_and(|p| p.touching());
                    !touching || settled(spheres.body[other as usize] as usize)
                });
                let no_moving_wall = adj_w.of(k).iter().all(|&e| {
                    let w = &slots[(e >> 1) as usize];
                    !w.state.touching()
                        || walls[w.b as usize].velocity == nalgebra::Vector3::zeros()
                });
                partners_settled && no_moving_wall
            })
            .collect();
        let b = &mut self.bodies;
        for k in falling {
            // Its (tiny) kinetic energy leaves the balance as "put to sleep".
            self.ledger.slept += b.kinetic_at_step[k];
            b.kinetic_at_step[k] = 0.0;
            b.velocity[k] = Default::default();
            b.angular_momentum[k] = Default::default();
            b.angular_velocity[k] = Default::default();
            b.asleep[k] = true;
            self.sleep_stats.fell_asleep += 1;
        }
    }
}
