//! Energy accounting: what the bodies and contacts hold, what dissipation has taken, what
//! moving walls have given, and what left with removed bodies. Their balance closes for a
//! stable run and is a diagnostic of the time step.

use super::contact::linear::Dissipation;
use serde::Serialize;

/// The ledger at one instant, J.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct EnergyReport {
    pub kinetic_translational: f64,
    pub kinetic_rotational: f64,
    /// Kinetic energy at the full step as leapfrog sees it (`m v(t-dt/2).v(t+dt/2) / 2`,
    /// which a linear spring conserves exactly together with its elastic energy).
    pub kinetic_at_step: f64,
    /// `-sum m g . x` (zero at `z = 0` for gravity along `-z`).
    pub gravitational: f64,
    /// Normal and tangential springs.
    pub elastic: f64,
    /// By the normal dashpots (and the force cut at zero).
    pub dissipated_normal: f64,
    /// By the Coulomb sliders.
    pub dissipated_friction: f64,
    /// By Cundall's local damping.
    pub dissipated_damping: f64,
    /// Work done by moving walls on the bodies.
    pub wall_work: f64,
    /// Mechanical energy of removed bodies (and springs of their contacts).
    pub removed: f64,
    /// Kinetic energy of bodies when they were put to sleep.
    pub slept: f64,
    /// Everything held, dissipated or removed, less the wall work: constant when balanced.
    pub total: f64,
    /// `total` minus its value at the first step.
    pub error: f64,
}

impl EnergyReport {
    /// Adds one contact's springs (their elastic energy, J).
    pub fn add_springs(&mut self, elastic: f64) {
        self.elastic += elastic;
    }

    /// Adds what contacts dissipated and the work walls did through them.
    pub fn add_books(&mut self, dissipated: Dissipation, wall_work: f64) {
        self.dissipated_normal += dissipated.normal;
        self.dissipated_friction += dissipated.friction;
        self.wall_work += wall_work;
    }

    pub fn kinetic(&self) -> f64 {
        self.kinetic_translational + self.kinetic_rotational
    }

    pub fn dissipated(&self) -> f64 {
        self.dissipated_normal + self.dissipated_friction + self.dissipated_damping
    }
}

/// The books of contacts that are gone: what they dissipated, the work their walls did and
/// the springs they held when dropped. The sphere pairs book their dissipation here as it
/// happens (they keep no books of their own).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ClosedContacts {
    pub dissipated: Dissipation,
    pub wall_work: f64,
    pub elastic: f64,
}

impl ClosedContacts {
    /// Books a contact slot that is dropped from the lists: its springs' energy (J), and its
    /// books where it kept them itself (zero for a sphere pair, booked as it went).
    pub fn close(&mut self, elastic: f64, dissipated: Dissipation, wall_work: f64) {
        self.dissipated += dissipated;
        self.wall_work += wall_work;
        self.elastic += elastic;
    }

    /// Adds these books to a report (the springs of dropped contacts count as removed).
    pub fn add_to(&self, r: &mut EnergyReport) {
        r.add_books(self.dissipated, self.wall_work);
        r.removed += self.elastic;
    }
}

/// Energy of contacts and bodies that no longer exist, and the reference total.
#[derive(Clone, Debug, Default)]
pub(crate) struct Ledger {
    pub contacts: ClosedContacts,
    pub closed_damping: f64,
    /// Mechanical energy of removed bodies.
    pub removed: f64,
    pub slept: f64,
    pub baseline: Option<f64>,
    pub peak_mechanical: f64,
    /// The largest overlap seen, as a fraction of the smaller radius (a stability record).
    pub peak_overlap: f64,
}

impl Ledger {
    /// Adds the closed books to a report of the live ones and computes the totals.
    pub fn complete(&self, r: &mut EnergyReport) {
        self.contacts.add_to(r);
        r.dissipated_damping += self.closed_damping;
        r.removed += self.removed;
        r.slept += self.slept;
        r.total =
            r.kinetic_at_step + r.gravitational + r.elastic + r.dissipated() + r.removed + r.slept
                - r.wall_work;
        r.error = self.baseline.map_or(0.0, |b| r.total - b);
    }
}
