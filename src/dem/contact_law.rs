//! The contact law of method.md §2: a linear spring–dashpot without tension in the normal
//! direction, an incremental tangential spring with a Coulomb slider, and the two recipes
//! that turn a restitution coefficient into the normal dashpot `c_n`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How `c_n` follows from `e_n`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DampingRecipe {
    /// Exact inversion of the restitution of a linear dashpot cut at zero force
    /// (Schwager & Pöschel 2007), used by the clump runs.
    #[default]
    Exact,
    /// Damping ratio `beta_n = -ln e / sqrt(ln^2 e + pi^2)`, used by the potential-particle runs.
    Ratio,
}

/// Restitution of a linear spring–dashpot collision whose force is cut at zero, as a function
/// of the dimensionless damping `b = beta / omega_0` (`beta = c_n / 2m`, `omega_0 = sqrt(K_n/m)`).
pub fn restitution_of_damping(b: f64) -> f64 {
    if b <= 0.0 {
        return 1.0;
    }
    let half = std::f64::consts::FRAC_1_SQRT_2;
    if b < half {
        let w = (1.0 - b * b).sqrt();
        (-(b / w) * (PI - (2.0 * b * w / (w * w - b * b)).atan())).exp()
    } else if b <= 1.0 {
        let w = (1.0 - b * b).sqrt();
        if w == 0.0 {
            // Critical damping: the limit of the middle case, b/w * atan(2bw/(b²-w²)) -> 2.
            return (-2.0f64).exp();
        }
        (-(b / w) * (2.0 * b * w / (b * b - w * w)).atan()).exp()
    } else {
        let o = (b * b - 1.0).sqrt();
        (-(b / o) * ((b + o) / (b - o)).ln()).exp()
    }
}

/// Dimensionless damping `b = c_n / (2 sqrt(m K_n))` that gives restitution `e` by `recipe`.
pub fn damping_for_restitution(e: f64, recipe: DampingRecipe) -> f64 {
    assert!(
        e > 0.0 && e <= 1.0,
        "restitution must be in (0, 1], got {e}"
    );
    if e >= 1.0 {
        return 0.0;
    }
    let log_ratio = -e.ln() / (e.ln().powi(2) + PI * PI).sqrt();
    match recipe {
        DampingRecipe::Ratio => log_ratio,
        DampingRecipe::Exact => invert_restitution(e, log_ratio),
    }
}

/// Newton iterations on `ln e(b) = ln e`, kept inside a bracket that bisection shrinks
/// whenever a Newton step would leave it (`e(b)` decreases monotonically).
fn invert_restitution(e: f64, guess: f64) -> f64 {
    let target = e.ln();
    let g = |b: f64| restitution_of_damping(b).ln() - target;
    let (mut lo, mut hi) = (0.0, 1.0);
    while g(hi) > 0.0 {
        lo = hi;
        hi *= 2.0;
    }
    let mut b = guess.clamp(lo, hi);
    for _ in 0..100 {
        let gb = g(b);
        if gb > 0.0 {
            lo = b;
        } else {
            hi = b;
        }
        let h = 1e-7 * b.max(1e-3);
        let slope = (g(b + h) - g(b - h)) / (2.0 * h);
        let mut next = b - gb / slope;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - b).abs() <= 1e-15 * b.max(1e-12) {
            return next;
        }
        b = next;
    }
    b
}

/// Properties of one contact drawn when it is created (the stiffnesses are the model's,
/// the same for every contact: [`Stiffness`]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactProps {
    pub cn: f64,
    /// Coulomb coefficient `tan(phi)`.
    pub mu: f64,
}

/// The two spring constants of the contact model, N/m.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Stiffness {
    pub kn: f64,
    pub kt: f64,
}

/// Energy taken by a contact's dashpot (and the force cut at zero) and by its slider, J.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dissipation {
    pub normal: f64,
    pub friction: f64,
}

impl std::ops::AddAssign for Dissipation {
    fn add_assign(&mut self, other: Self) {
        self.normal += other.normal;
        self.friction += other.friction;
    }
}

/// The persistent part of a contact: its drawn properties, the tangential spring and what
/// the next evaluation needs to book the last one's work. 80 bytes, read and written by
/// every step of every contact: what it dissipates is returned to the caller (who sums it
/// where it likes, a block of contacts at a time for the sphere pairs), not kept here.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactState {
    pub props: ContactProps,
    /// Whether `props` has been drawn for this pair (drawn at first touch).
    pub has_props: bool,
    pub touching: bool,
    /// Tangential spring elongation, kept in the tangent plane.
    pub ut: Vector3<f64>,
    /// Overlap and normal force at the last evaluation.
    pub overlap: f64,
    pub normal_force: f64,
    /// Non-elastic part of the last normal force, `F_n - K_n u_n`, and the overlap rate it
    /// was computed with: leapfrog applies that force over the step centred on it, so its
    /// work is booked at the next evaluation, with the mean of the two rates.
    pending_force: f64,
    pending_rate: f64,
}

/// What one evaluation of the law returns.
pub struct LawOutput {
    /// Force on the second body (the first gets the opposite).
    pub force: Vector3<f64>,
    /// Energy dissipated since the last evaluation.
    pub dissipated: Dissipation,
}

impl ContactState {
    /// Evaluates the law for a touching pair: `n` the unit normal from the first to the second
    /// body, `un > 0` the overlap, `vrel` the velocity of the second surface relative to the
    /// first at the contact point, `spin` the bodies' mean angular velocity about `n`.
    #[inline]
    pub fn evaluate(
        &mut self,
        k: Stiffness,
        n: Vector3<f64>,
        un: f64,
        vrel: Vector3<f64>,
        spin: f64,
        dt: f64,
    ) -> LawOutput {
        let p = self.props;
        let mut dissipated = Dissipation::default();
        let un_dot = -vrel.dot(&n);
        let fn_trial = k.kn * un + p.cn * un_dot;
        let fn_ = fn_trial.max(0.0);
        if self.touching {
            dissipated.normal = self.pending_force * 0.5 * (self.pending_rate + un_dot) * dt;
        }
        self.pending_force = fn_ - k.kn * un;
        self.pending_rate = un_dot;

        // Carry the spring into the current tangent plane (and along the bodies' twist),
        // keeping its length, as YADE's ScGeom does.
        let mut ut = self.ut;
        if self.touching {
            let len2 = ut.norm_squared();
            if len2 > 0.0 {
                ut -= n * n.dot(&ut);
                ut += n.cross(&ut) * (spin * dt);
                let new_len2 = ut.norm_squared();
                if new_len2 > 0.0 {
                    ut *= (len2 / new_len2).sqrt();
                }
            }
        } else {
            ut = Vector3::zeros();
        }
        let vt = vrel - n * vrel.dot(&n);
        let trial = ut + vt * dt;
        let limit = p.mu * fn_;
        // Compared squared: a sticking contact (most of them) takes no square root.
        let trial2 = k.kt * k.kt * trial.norm_squared();
        let ut_new = if trial2 > limit * limit {
            let trial_force = trial2.sqrt();
            let kept = if trial_force > 0.0 {
                trial * (limit / trial_force)
            } else {
                trial
            };
            // Work of the mean spring force against the slip (trapezoid, as the springs'
            // own energy is booked): the slider takes what the spring did not store.
            dissipated.friction = 0.5 * k.kt * (ut + kept).dot(&(trial - kept));
            kept
        } else {
            trial
        };
        self.ut = ut_new;
        self.overlap = un;
        self.normal_force = fn_;
        self.touching = true;
        LawOutput {
            force: n * fn_ - ut_new * k.kt,
            dissipated,
        }
    }

    /// Ends a contact found apart: forgets its spring and clears its output slot (no-op for
    /// a pair that was not touching). Returns what the last force dissipated.
    #[inline]
    pub fn release<T: Default>(&mut self, out: &mut T, dt: f64) -> Dissipation {
        if self.touching {
            *out = T::default();
            self.separate(dt)
        } else {
            Dissipation::default()
        }
    }

    /// Forgets the spring of a pair that no longer touches (its drawn properties stay);
    /// returns what the last force dissipated.
    #[inline]
    fn separate(&mut self, dt: f64) -> Dissipation {
        // The last rate stands in for the unknown centred one.
        let normal = self.pending_force * self.pending_rate * dt;
        self.pending_force = 0.0;
        self.touching = false;
        self.ut = Vector3::zeros();
        Dissipation {
            normal,
            friction: 0.0,
        }
    }

    /// Elastic energy stored in the springs.
    pub fn elastic_energy(&self, k: Stiffness) -> f64 {
        if !self.touching {
            return 0.0;
        }
        0.5 * k.kn * self.overlap * self.overlap + 0.5 * k.kt * self.ut.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The state the law rewrites every step stays small: it is the largest stream of a
    /// large packing's step (issue 7).
    #[test]
    fn contact_state_is_80_bytes() {
        assert_eq!(std::mem::size_of::<ContactState>(), 80);
    }
}
