//! The contact law (docs/physics.md#contact-law): a linear spring–dashpot without tension in
//! the normal direction, an incremental tangential spring with a Coulomb slider, and the two
//! recipes that turn a restitution coefficient into the normal dashpot `c_n`
//! (docs/physics.md#damping-recipes).

use super::law::Law;
use crate::codec::{Reader, Writer};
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

impl Dissipation {
    /// For a saved world: both books, exact.
    pub(crate) fn write(&self, w: &mut Writer) {
        w.f64(self.normal);
        w.f64(self.friction);
    }

    pub(crate) fn read(r: &mut Reader) -> Result<Self, String> {
        Ok(Self {
            normal: r.f64()?,
            friction: r.f64()?,
        })
    }
}

impl std::ops::AddAssign for Dissipation {
    fn add_assign(&mut self, other: Self) {
        self.normal += other.normal;
        self.friction += other.friction;
    }
}

/// The persistent part of a contact: its drawn properties, the tangential spring and what
/// the next evaluation needs to book the last one's work. 64 bytes, one cache line, read
/// and written by every step of every contact (the largest stream of a large packing's
/// step): what it dissipates is returned to the caller (who sums it where it likes, a block
/// of contacts at a time for the sphere pairs), not kept here; the normal force is derived
/// ([`Self::normal_force`]); and its two flags live in values that mean nothing while the
/// flag is down: `props.mu` is NaN until the properties are drawn, the overlap NaN while
/// the pair does not touch.
#[derive(Clone, Copy, Debug)]
pub struct ContactState {
    /// Drawn at first touch ([`Self::has_props`]).
    pub props: ContactProps,
    /// Tangential spring elongation, kept in the tangent plane.
    pub ut: Vector3<f64>,
    /// Overlap at the last evaluation; NaN while the pair does not touch.
    overlap: f64,
    /// Non-elastic part of the last normal force, `F_n - K_n u_n`, and the overlap rate it
    /// was computed with: leapfrog applies that force over the step centred on it, so its
    /// work is booked at the next evaluation, with the mean of the two rates.
    pending_force: f64,
    pending_rate: f64,
}

impl Default for ContactState {
    /// Not touching, properties not drawn.
    fn default() -> Self {
        Self {
            props: ContactProps::UNDRAWN,
            ut: Vector3::zeros(),
            overlap: f64::NAN,
            pending_force: 0.0,
            pending_rate: 0.0,
        }
    }
}

impl ContactProps {
    /// Properties not drawn yet.
    pub const UNDRAWN: Self = Self {
        cn: f64::NAN,
        mu: f64::NAN,
    };
}

/// What one evaluation of the law returns.
pub struct LawOutput {
    /// Force on the second body (the first gets the opposite).
    pub force: Vector3<f64>,
    /// Energy dissipated since the last evaluation.
    pub dissipated: Dissipation,
}

impl ContactState {
    /// Whether the properties have been drawn for this pair (at first touch).
    #[inline]
    pub fn has_props(&self) -> bool {
        !self.props.mu.is_nan()
    }

    /// The properties are drawn again at next touch (a new contact model).
    pub fn forget_props(&mut self) {
        self.props = ContactProps::UNDRAWN;
    }

    /// Whether the pair touched at the last evaluation.
    #[inline]
    pub fn touching(&self) -> bool {
        !self.overlap.is_nan()
    }

    /// Overlap at the last evaluation, m (0 while not touching).
    pub fn overlap(&self) -> f64 {
        if self.touching() { self.overlap } else { 0.0 }
    }

    /// Normal force at the last evaluation, N (0 while not touching): the elastic part
    /// `K_n u_n` plus the pending rest, `F_n` to within a rounding of it (exact where the
    /// force was cut at zero).
    pub fn normal_force(&self, law: &impl Law, wall: bool, r_eff: f64) -> f64 {
        if self.touching() {
            let k = law.local(wall, self.props.cn, self.overlap, r_eff);
            self.pending_force + k.kn * self.overlap
        } else {
            0.0
        }
    }

    /// A state touching at `overlap` (tests of the lists that carry states about).
    #[cfg(test)]
    pub(crate) fn touching_at(overlap: f64) -> Self {
        Self {
            overlap,
            ..Self::default()
        }
    }

    /// Evaluates the law for a touching pair: `n` the unit normal from the first to the second
    /// body, `un > 0` the overlap, `vrel` the velocity of the second surface relative to the
    /// first at the contact point, `spin` the bodies' mean angular velocity about `n`;
    /// `wall` and `r_eff` (the contact's effective radius) for laws whose springs depend on
    /// them.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate<L: Law>(
        &mut self,
        law: &L,
        wall: bool,
        r_eff: f64,
        n: Vector3<f64>,
        un: f64,
        vrel: Vector3<f64>,
        spin: f64,
        dt: f64,
    ) -> LawOutput {
        let p = self.props;
        let k = law.local(wall, p.cn, un, r_eff);
        let mut dissipated = Dissipation::default();
        let un_dot = -vrel.dot(&n);
        let fn_trial = k.kn * un + k.cn * un_dot;
        let fn_ = fn_trial.max(0.0);
        let touching = self.touching();
        if touching {
            dissipated.normal = self.pending_force * 0.5 * (self.pending_rate + un_dot) * dt;
        }
        self.pending_force = fn_ - k.kn * un;
        self.pending_rate = un_dot;

        // Carry the spring into the current tangent plane (and along the bodies' twist),
        // keeping its length, as YADE's ScGeom does.
        let mut ut = self.ut;
        if touching {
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
        let sliding = trial2 > limit * limit;
        let ut_new = if sliding {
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
        let mut force = n * fn_ - ut_new * k.kt;
        if law.damps_tangent() && !sliding {
            // The tangential dashpot of a sticking contact (the slider caps the spring alone,
            // and a sliding contact has no dashpot, as in LIGGGHTS); booked with the
            // normal dashpots.
            force -= vt * k.ct;
            dissipated.normal += k.ct * vt.norm_squared() * dt;
        }
        LawOutput { force, dissipated }
    }

    /// Ends a contact found apart: forgets its spring and clears its output slot (no-op for
    /// a pair that was not touching). Returns what the last force dissipated.
    #[inline]
    pub fn release<T: Default>(&mut self, out: &mut T, dt: f64) -> Dissipation {
        if self.touching() {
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
        self.overlap = f64::NAN;
        self.ut = Vector3::zeros();
        Dissipation {
            normal,
            friction: 0.0,
        }
    }

    /// Writes the state for a saved world as ten exact words (see `to_words`).
    pub(crate) fn write(self, w: &mut Writer, normal_force: f64) {
        self.to_words(normal_force).iter().for_each(|&v| w.u64(v));
    }

    /// The state [`Self::write`] wrote.
    pub(crate) fn read(r: &mut Reader) -> Result<Self, String> {
        let mut w = [0u64; 10];
        for v in &mut w {
            *v = r.u64()?;
        }
        Ok(Self::from_words(w))
    }

    /// The state as ten exact words: the two flags in one word, the values, and the normal
    /// force (given, for a reader that wants it; derived again on reading).
    fn to_words(self, normal_force: f64) -> [u64; 10] {
        let flags = self.has_props() as u64 | (self.touching() as u64) << 1;
        let f = [
            self.props.cn,
            self.props.mu,
            self.ut.x,
            self.ut.y,
            self.ut.z,
            self.overlap(),
            normal_force,
            self.pending_force,
            self.pending_rate,
        ];
        let mut w = [flags; 10];
        for (w, f) in w[1..].iter_mut().zip(f) {
            *w = f.to_bits();
        }
        w
    }

    /// The state [`Self::to_words`] gave.
    fn from_words(w: [u64; 10]) -> Self {
        let f = |i: usize| f64::from_bits(w[i]);
        let (has_props, touching) = (w[0] & 1 == 1, w[0] & 2 == 2);
        Self {
            props: if has_props {
                ContactProps { cn: f(1), mu: f(2) }
            } else {
                ContactProps::UNDRAWN
            },
            ut: Vector3::new(f(3), f(4), f(5)),
            overlap: if touching { f(6) } else { f64::NAN },
            pending_force: f(8),
            pending_rate: f(9),
        }
    }

    /// Elastic energy stored in the springs (the tangential spring's at its stiffness now:
    /// exact for the linear law, an estimate for Hertz–Mindlin's, whose tangential stiffness
    /// changes with the overlap).
    pub fn elastic_energy(&self, law: &impl Law, wall: bool, r_eff: f64) -> f64 {
        if !self.touching() {
            return 0.0;
        }
        let k = law.local(wall, self.props.cn, self.overlap, r_eff);
        law.normal_energy_factor() * k.kn * self.overlap * self.overlap
            + 0.5 * k.kt * self.ut.norm_squared()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The state the law rewrites every step stays small: it is the largest stream of a
    /// large packing's step.
    #[test]
    fn contact_state_is_one_cache_line() {
        assert_eq!(std::mem::size_of::<ContactState>(), 64);
    }

    /// The flags kept in NaNs, and the derived normal force: `F_n = K_n u_n + C_n du_n/dt`
    /// to within a rounding of it (the elastic part added back to the pending rest; 1e-15
    /// relative covers the two roundings), exactly zero where the dashpot pulls harder than
    /// the spring pushes (the force cut at zero), and zero once the pair has parted.
    #[test]
    fn flags_and_normal_force_come_from_the_values_kept() {
        let k = Stiffness { kn: 1e5, kt: 5e4 };
        let mut s = ContactState::default();
        assert!(!s.touching() && !s.has_props());
        s.props = ContactProps { cn: 2.0, mu: 0.5 };
        assert!(s.has_props() && !s.touching());
        let n = Vector3::z();
        let (un, dt) = (1e-5, 1e-6);
        // Approaching at 0.1 m/s: the dashpot adds to the spring.
        s.evaluate(&k, false, 1.0, n, un, -n * 0.1, 0.0, dt);
        assert!(s.touching());
        let expected = k.kn * un + 2.0 * 0.1;
        assert!((s.normal_force(&k, false, 1.0) - expected).abs() <= 1e-15 * expected);
        assert_eq!(s.overlap(), un);
        // Parting at 10 m/s: the dashpot's pull exceeds the spring, the force is cut at 0.
        s.evaluate(&k, false, 1.0, n, un, n * 10.0, 0.0, dt);
        assert_eq!(s.normal_force(&k, false, 1.0), 0.0);
        s.release(&mut (), dt);
        assert!(!s.touching() && s.has_props());
        assert_eq!((s.normal_force(&k, false, 1.0), s.overlap()), (0.0, 0.0));
        s.forget_props();
        assert!(!s.has_props());
    }
}
