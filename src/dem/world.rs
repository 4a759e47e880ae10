//! The simulated world and its time step, in named stages (ARCHITECTURE.md):
//! sphere poses → broad phase (when stale) → contact law per pair → gather per body and
//! integrate → move walls → checks.
//!
//! Determinism: every pair's force goes into its own slot; bodies gather their slots through
//! an adjacency list sorted by slot, so floating-point sums never depend on the thread count.

use super::bodies::{Bodies, Spheres};
use super::contact_law::{ContactState, Dissipation};
use super::energy::{EnergyReport, Ledger};
use super::error::Unstable;
use super::material::{ContactModel, pair_identity, wall_identity};
use super::neighbors::candidate_pairs;
use super::pieces::Pieces;
use super::potential::{DetectionStats, PotentialGrain, PotentialSet};
use super::rows::csr;
use super::shape::ClumpTemplate;
use super::slots::merge;
use super::walls::Wall;
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::time::{Duration, Instant};

mod order;
mod pairs;
mod removal;
mod saved;
pub use saved::STATE_VERSION;
mod sleep;
use super::split::{
    BODY_PIECE, BOOK_PIECE_BLOCKS, PAIR_PIECE_BLOCKS, POSE_PIECE, WALL_PIECE, piece,
};
use pairs::{BOOK_BLOCK, NO_CONTACT, OPENING, PAIR_BLOCK, SpherePairs};
use sleep::WakeFlags;
pub use sleep::{SLEEP_PASS_INTERVAL, SleepRule, SleepStats, is_calm};

/// Every numerical knob of the kernel, in one place.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Time step, s.
    pub dt: f64,
    pub gravity: Vector3<f64>,
    pub contact: ContactModel,
    /// Seed of the per-contact property draws.
    pub seed: u64,
    /// Cundall's non-viscous local damping coefficient (0 switches it off).
    pub local_damping: f64,
    /// Whether the local damping also acts on a body that touches nothing, where it lowers
    /// gravity's net pull to `(1 - local_damping) g`; `false` damps only bodies in contact.
    pub damp_in_flight: bool,
    /// Verlet skin as a fraction of the smallest member radius.
    pub skin_fraction: f64,
    /// An overlap beyond this fraction of the smaller radius stops the run as unstable.
    pub max_overlap_fraction: f64,
    /// Steps between the energy-balance stability checks.
    pub check_interval: u64,
    /// Energy gained beyond the balance, as a fraction of the energy scale (dissipated plus
    /// peak mechanical), that stops the run as unstable.
    pub energy_growth_tolerance: f64,
    /// Sleeping bodies (`None`: every body is integrated every step); see `world::sleep`.
    pub sleep: Option<SleepRule>,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            dt: 1e-5,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            contact: ContactModel::study_default(),
            seed: 0,
            local_damping: 0.0,
            damp_in_flight: true,
            skin_fraction: 0.3,
            max_overlap_fraction: 0.3,
            check_interval: 100,
            energy_growth_tolerance: 0.1,
            sleep: None,
        }
    }
}

/// Output of a contact evaluation, read by the gather.
#[derive(Clone, Copy, Debug, Default)]
struct ContactOut {
    /// Force on the second partner (the sphere, for a wall contact).
    force: Vector3<f64>,
    point: Vector3<f64>,
}

/// The output of a pair apart: no force (at a finite point, so that its torque is zero).
const NO_FORCE: ContactOut = ContactOut {
    force: Vector3::new(0.0, 0.0, 0.0),
    point: Vector3::new(0.0, 0.0, 0.0),
};

#[derive(Clone, Debug, Default)]
struct WallSlot {
    sphere: u32,
    wall: u32,
    key: u64,
    state: ContactState,
    /// What this contact has dissipated, J (a few walls' contacts keep their own books).
    dissipated: Dissipation,
    /// Work the wall has done on the sphere, J.
    work: f64,
}

/// Compressed adjacency: for body `k`, `entries[start[k]..start[k + 1]]`.
#[derive(Clone, Debug, Default)]
struct Adjacency {
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Adjacency {
    fn of(&self, k: usize) -> &[u32] {
        &self.entries[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// A touching contact as seen from outside the kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactView {
    /// Body index of the first partner.
    pub body_a: usize,
    pub member_a: u32,
    /// The other partner.
    pub other: Partner,
    pub point: Vector3<f64>,
    /// Force on `body_a`, N.
    pub force_on_a: Vector3<f64>,
    pub overlap: f64,
    pub normal_force: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partner {
    Body { index: usize, member: u32 },
    Wall(usize),
}

/// A body taken out of the world (a lost grain).
#[derive(Clone, Debug, PartialEq)]
pub struct RemovedBody {
    pub uid: u32,
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

/// Cloning gives an independent world in the same state (the benchmark runs one packing
/// on 1 and on 2 threads and compares the bits).
#[derive(Clone)]
pub struct World {
    /// Changed only through the setters, which keep the energy books and the sleep state
    /// consistent with it.
    params: Params,
    templates: Vec<ClumpTemplate>,
    bodies: Bodies,
    spheres: Spheres,
    walls: Vec<Wall>,
    /// Sphere–sphere candidates and contacts (`world::pairs`).
    pairs: SpherePairs,
    wall_slots: Vec<WallSlot>,
    wall_out: Vec<ContactOut>,
    body_pairs: Adjacency,
    body_walls: Adjacency,
    /// The smallest sphere radius, of which the skin is a fraction (kept, not searched for
    /// every step: a sweep of a large packing's radii).
    r_min: f64,
    built_sphere_pos: Vec<Vector3<f64>>,
    built_wall_pos: Vec<Vector3<f64>>,
    layout_dirty: bool,
    lists_stale: bool,
    next_uid: u32,
    step: u64,
    time: f64,
    rebuilds: u64,
    ledger: Ledger,
    stage_times: StageTimes,
    /// Potential-particle contacts; `None` for a clump world (see `potential::set`).
    potential: Option<Box<PotentialSet>>,
    wake: WakeFlags,
    sleep_stats: SleepStats,
}

/// Wall time per stage of the step (as rapier's counters): where a step's time goes.
#[derive(Clone, Debug, Default)]
pub struct StageTimes {
    pub steps: u64,
    /// Contact-list rebuilds (cell grid, merge of persistent state, adjacency).
    pub broad_phase: Duration,
    /// Sphere–sphere contact law.
    pub pair_law: Duration,
    /// Sphere–wall contact law.
    pub wall_law: Duration,
    /// Gather per body, gravity, damping, leapfrog, wall motion.
    pub integrate: Duration,
    /// Member-sphere poses from body poses.
    pub poses: Duration,
    /// Energy balance and stability checks.
    pub checks: Duration,
}

impl StageTimes {
    /// `(name, share of the total)` for each stage.
    pub fn shares(&self) -> Vec<(&'static str, f64)> {
        let parts = self.seconds();
        let total: f64 = parts.iter().map(|p| p.1).sum();
        parts
            .iter()
            .map(|(n, d)| (*n, d / total.max(f64::MIN_POSITIVE)))
            .collect()
    }

    /// `(name, seconds)` for each stage.
    pub fn seconds(&self) -> [(&'static str, f64); 6] {
        [
            ("broad-phase", self.broad_phase),
            ("pair-law", self.pair_law),
            ("wall-law", self.wall_law),
            ("integrate", self.integrate),
            ("poses", self.poses),
            ("checks", self.checks),
        ]
        .map(|(n, d)| (n, d.as_secs_f64()))
    }
}

impl World {
    pub fn new(params: Params, templates: Vec<ClumpTemplate>) -> Self {
        Self {
            params,
            templates,
            bodies: Bodies::default(),
            spheres: Spheres::default(),
            walls: Vec::new(),
            pairs: SpherePairs::default(),
            wall_slots: Vec::new(),
            wall_out: Vec::new(),
            body_pairs: Adjacency::default(),
            body_walls: Adjacency::default(),
            r_min: f64::INFINITY,
            built_sphere_pos: Vec::new(),
            built_wall_pos: Vec::new(),
            layout_dirty: true,
            lists_stale: true,
            next_uid: 0,
            step: 0,
            time: 0.0,
            rebuilds: 0,
            ledger: Ledger::default(),
            stage_times: StageTimes::default(),
            potential: None,
            wake: WakeFlags::default(),
            sleep_stats: SleepStats::default(),
        }
    }

    /// A world of potential particles: template `t` is `grains[t]`'s tracking template, and
    /// its bodies meet through the potential-particle contact set instead of sphere pairs.
    pub fn potential(params: Params, grains: Vec<PotentialGrain>) -> Self {
        let templates = grains.iter().map(|g| g.template.clone()).collect();
        let mut world = Self::new(params, templates);
        world.potential = Some(Box::new(PotentialSet::new(grains)));
        world
    }

    /// Detection counters of a potential-particle world (`None` for clumps).
    pub fn potential_stats(&self) -> Option<DetectionStats> {
        self.potential.as_ref().map(|p| p.stats())
    }

    pub fn templates(&self) -> &[ClumpTemplate] {
        &self.templates
    }

    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// Member spheres in world coordinates (current after every step).
    pub fn spheres(&mut self) -> &Spheres {
        self.refresh_layout();
        &self.spheres
    }

    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Walls may be moved, given velocities or switched off between steps.
    pub fn walls_mut(&mut self) -> &mut Vec<Wall> {
        self.lists_stale = true;
        self.wake_all();
        &mut self.walls
    }

    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.lists_stale = true;
        self.walls.len() - 1
    }

    pub fn step_count(&self) -> u64 {
        self.step
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// How many times the contact lists have been rebuilt.
    pub fn rebuild_count(&self) -> u64 {
        self.rebuilds
    }

    /// Adds a body of `template` with density `rho`; `orientation` maps the template's
    /// principal frame to the world. Returns the body's stable uid.
    #[allow(clippy::too_many_arguments)]
    pub fn add_body(
        &mut self,
        template: usize,
        rho: f64,
        position: Vector3<f64>,
        orientation: UnitQuaternion<f64>,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> u32 {
        let t = &self.templates[template];
        let mass = rho * t.volume;
        let mut inertia = t.principal_inertia_per_density * rho;
        if t.is_isotropic(1e-3) {
            // Numerically isotropic: rotate it as a sphere with the mean moment.
            inertia = Vector3::repeat(inertia.sum() / 3.0);
        }
        let lb = orientation.inverse_transform_vector(&angular_velocity);
        let l = orientation.transform_vector(&lb.component_mul(&inertia));
        let uid = self.next_uid;
        self.next_uid += 1;
        let b = &mut self.bodies;
        b.uid.push(uid);
        b.template.push(template as u32);
        b.position.push(position);
        b.orientation.push(orientation);
        b.velocity.push(velocity);
        b.angular_momentum.push(l);
        b.angular_velocity.push(angular_velocity);
        b.mass.push(mass);
        b.inertia.push(inertia);
        b.force.push(Vector3::zeros());
        b.kinetic_at_step
            .push(0.5 * mass * velocity.norm_squared() + 0.5 * angular_velocity.dot(&l));
        b.damping_dissipated.push(0.0);
        b.asleep.push(false);
        b.calm_steps.push(0);
        self.layout_dirty = true;
        self.ledger.baseline = None;
        uid
    }

    /// Sets a body's velocities (e.g. a test's initial condition).
    pub fn set_velocity(&mut self, body: usize, v: Vector3<f64>, omega: Vector3<f64>) {
        let b = &mut self.bodies;
        b.velocity[body] = v;
        let q = b.orientation[body];
        let lb = q.inverse_transform_vector(&omega);
        b.angular_momentum[body] = q.transform_vector(&lb.component_mul(&b.inertia[body]));
        b.angular_velocity[body] = omega;
        b.kinetic_at_step[body] =
            0.5 * b.mass[body] * v.norm_squared() + 0.5 * omega.dot(&b.angular_momentum[body]);
        b.asleep[body] = false;
        b.calm_steps[body] = 0;
        self.ledger.baseline = None;
    }

    /// Changes gravity. The potential energy's reference changes with it, so the energy
    /// balance starts again from the current state.
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.params.gravity = g;
        self.ledger.baseline = None;
        self.wake_all();
    }

    /// The world's parameters (read only: each has its setter).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The time step from the next step on.
    pub fn set_time_step(&mut self, dt: f64) {
        self.params.dt = dt;
    }

    /// The sleep rule from now on (`None`: every body awake and none falls asleep).
    pub fn set_sleep_rule(&mut self, rule: Option<SleepRule>) {
        self.params.sleep = rule;
        if rule.is_none() {
            self.wake_all();
        }
    }

    /// Cundall's local damping from now on (a settled packing left to itself, a phase's own
    /// value); the energy books keep what it dissipated so far.
    pub fn set_local_damping(&mut self, lambda: f64) {
        self.params.local_damping = lambda;
    }

    /// Replaces the contact model; every existing contact draws its properties again
    /// (the collapse takes the run's values after a generation with `phi_gen`).
    pub fn set_contact_model(&mut self, model: ContactModel) {
        self.params.contact = model;
        self.wake_all();
        for p in &mut self.pairs.state {
            p.forget_props();
        }
        for w in &mut self.wall_slots {
            w.state.forget_props();
        }
        if let Some(pp) = &mut self.potential {
            pp.redraw_properties();
        }
    }

    /// Removes the bodies marked in `remove`; their energy is booked as removed.
    pub fn remove_bodies(&mut self, remove: &[bool]) -> Vec<RemovedBody> {
        assert_eq!(remove.len(), self.bodies.len());
        let mut removed = Vec::new();
        for (k, &r) in remove.iter().enumerate() {
            if r {
                self.ledger.removed += self.body_mechanical_energy(k);
                self.ledger.closed_damping += self.bodies.damping_dissipated[k];
                removed.push(RemovedBody {
                    uid: self.bodies.uid[k],
                    position: self.bodies.position[k],
                    velocity: self.bodies.velocity[k],
                });
            }
        }
        if removed.is_empty() {
            return removed;
        }
        let keep: Vec<bool> = remove.iter().map(|r| !r).collect();
        if self.potential.is_some() {
            self.bodies.retain(&keep);
            self.layout_dirty = true;
            // Rebuild now, so that contact views never refer to stale sphere indices.
            self.refresh_layout();
            self.rebuild_lists();
        } else {
            // Bodies added since the last step get their spheres first (after the existing
            // ones, whose indices the lists hold).
            self.refresh_layout();
            // Out of the lists at once, without a new broad phase.
            self.drop_from_lists(&keep);
        }
        removed
    }

    fn body_mechanical_energy(&self, k: usize) -> f64 {
        let b = &self.bodies;
        b.kinetic_at_step[k] - b.mass[k] * self.params.gravity.dot(&b.position[k])
    }

    /// `sqrt(m_min / K_n)`, the time scale of the stiffest contact (docs/physics.md#time-step).
    pub fn t_ref(&self) -> f64 {
        let m_min = self
            .bodies
            .mass
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        (m_min / self.params.contact.kn).sqrt()
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), Unstable> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), Unstable> {
        let mut clock = Instant::now();
        let mut lap = |slot: &mut Duration| {
            let now = Instant::now();
            *slot += now - clock;
            clock = now;
        };
        self.refresh_layout();
        if self.lists_stale {
            self.rebuild_lists();
        }
        lap(&mut self.stage_times.broad_phase);
        self.wake.resize(self.bodies.len());
        let dt = self.params.dt;
        let pairs = self.pair_forces();
        lap(&mut self.stage_times.pair_law);
        let walls = self.wall_forces();
        lap(&mut self.stage_times.wall_law);
        let worst = max_ratio(pairs, walls);
        if let Some(pp) = &mut self.potential {
            let skin = self.params.skin_fraction * pp.grains()[0].shape.r;
            let worst = pp.forces(&self.bodies, &self.walls, &self.params, skin);
            lap(&mut self.stage_times.pair_law);
            self.ledger.peak_overlap = self.ledger.peak_overlap.max(worst.0);
            if worst.0 > self.params.max_overlap_fraction {
                let at = pp.describe(worst.1, &self.bodies, &self.walls);
                return Err(self.unstable(format!(
                    "overlap {:.3} of the smaller rounding radius at {at} (limit {})",
                    worst.0, self.params.max_overlap_fraction
                )));
            }
        }
        self.ledger.peak_overlap = self.ledger.peak_overlap.max(worst.0);
        if worst.0 > self.params.max_overlap_fraction {
            return Err(self.unstable(format!(
                "overlap {:.3} of the smaller radius at {} (limit {})",
                worst.0,
                self.describe_contact(worst.1),
                self.params.max_overlap_fraction
            )));
        }
        if self.ledger.baseline.is_none() {
            self.ledger.baseline = Some(self.energy().total);
        }
        let (bad, woken) = self.integrate();
        self.sleep_stats.woken += woken;
        if let Some(k) = bad {
            return Err(self.unstable(format!(
                "non-finite state of body {} (uid {})",
                k, self.bodies.uid[k]
            )));
        }
        for w in &mut self.walls {
            w.position += w.velocity * dt;
        }
        self.sleep_pass();
        lap(&mut self.stage_times.integrate);
        self.update_spheres();
        lap(&mut self.stage_times.poses);
        self.step += 1;
        self.time += dt;
        self.stage_times.steps += 1;
        if self.step.is_multiple_of(self.params.check_interval.max(1)) {
            self.check_energy()?;
        }
        lap(&mut self.stage_times.checks);
        Ok(())
    }

    /// Wall time spent in each stage of the step since the last reset.
    pub fn stage_times(&self) -> &StageTimes {
        &self.stage_times
    }

    pub fn reset_stage_times(&mut self) {
        self.stage_times = StageTimes::default();
    }

    fn unstable(&self, reason: String) -> Unstable {
        Unstable {
            step: self.step,
            reason,
            peak_overlap: self.ledger.peak_overlap,
            energy_error: self.energy_error_fraction(),
        }
    }

    /// `u64::MAX / 2 + k` encodes wall slot `k` in the overlap report.
    fn describe_contact(&self, code: u64) -> String {
        let uid = |s: u32| self.bodies.uid[self.spheres.body[s as usize] as usize];
        if code >= u64::MAX / 2 {
            let w = &self.wall_slots[(code - u64::MAX / 2) as usize];
            format!(
                "the contact of body uid {} with wall `{}`",
                uid(w.sphere),
                self.walls[w.wall as usize].name
            )
        } else {
            let (a, b) = self.pairs.ab[code as usize];
            format!("the contact of bodies uid {} and {}", uid(a), uid(b))
        }
    }

    fn refresh_layout(&mut self) {
        if !self.layout_dirty {
            return;
        }
        let s = &mut self.spheres;
        *s = Spheres::default();
        for k in 0..self.bodies.len() {
            let t = &self.templates[self.bodies.template[k] as usize];
            for (m, member) in t.members.iter().enumerate() {
                s.body.push(k as u32);
                s.member.push(m as u32);
                s.radius.push(member.radius);
                s.key.push(Spheres::key_of(self.bodies.uid[k], m as u32));
            }
        }
        let n = s.body.len();
        s.position = vec![Vector3::zeros(); n];
        self.layout_dirty = false;
        self.lists_stale = true;
        self.find_r_min();
        self.update_spheres();
    }

    /// Member positions from the body poses; marks the lists stale once a sphere or a wall
    /// has moved far enough to invalidate them.
    fn update_spheres(&mut self) {
        let b = &self.bodies;
        let s = &mut self.spheres;
        let built = &self.built_sphere_pos;
        let have_built = built.len() == s.body.len();
        let (templates, member) = (&self.templates, &s.member);
        let max_disp2 = (s.position.par_iter_mut(), s.body.par_iter())
            .into_par_iter()
            .enumerate()
            .with_min_len(piece(POSE_PIECE))
            .map(|(i, (p, &k))| {
                let k = k as usize;
                // The member's offset from its template (a few cached entries), not from a
                // per-sphere copy: one stream fewer in a large packing.
                *p = b.position[k] + b.member_arm(templates, k, member[i]);
                if have_built {
                    (*p - built[i]).norm_squared()
                } else {
                    f64::INFINITY
                }
            })
            .reduce(|| 0.0, f64::max);
        let skin = self.skin();
        let max_disp = max_disp2.sqrt();
        let wall_shift = self
            .walls
            .iter()
            .zip(&self.built_wall_pos)
            .map(|(w, p0)| w.support_shift(&(w.position - p0)))
            .fold(0.0, f64::max);
        if self.built_wall_pos.len() != self.walls.len()
            || 2.0 * max_disp >= skin
            || max_disp + wall_shift >= skin
        {
            self.lists_stale = true;
        }
    }

    fn skin(&self) -> f64 {
        let r_min = self.r_min;
        self.params.skin_fraction * if r_min.is_finite() { r_min } else { 0.0 }
    }

    /// Called whenever spheres come or go.
    fn find_r_min(&mut self) {
        self.r_min = (self.spheres.radius.iter().copied()).fold(f64::INFINITY, f64::min);
    }

    /// Broad phase and wall candidates; contact state is carried over by key.
    fn rebuild_lists(&mut self) {
        // Potential particles meet through their own set; their tracking spheres never touch.
        if let Some(pp) = &mut self.potential {
            pp.rebuild(
                &self.bodies,
                &self.walls,
                self.params.skin_fraction * pp.grains()[0].shape.r,
                self.params.contact.stiffness(),
            );
        }
        if self.reorder_due() {
            self.reorder_bodies();
        }
        self.build_lists();
    }

    /// The candidate lists from the spheres' and walls' positions as they are now (the
    /// rebuild's work after any renumbering; a restore calls it with the saved world's
    /// positions at its last rebuild).
    fn build_lists(&mut self) {
        let skin = self.skin();
        let spheres_interact = self.potential.is_none();
        let s = &self.spheres;
        let pairs = if spheres_interact {
            candidate_pairs(&s.position, &s.radius, &s.body, skin)
        } else {
            Vec::new()
        };
        let (ledger, k) = (&mut self.ledger, self.params.contact.stiffness());
        self.pairs.rebuild(pairs, &s.key, |p| {
            ledger.contacts.close(p, k, Dissipation::default(), 0.0)
        });

        let mut wall_candidates: Vec<((u32, u64), u32, u32)> = Vec::new();
        for (w, wall) in self.walls.iter().enumerate() {
            if !wall.active || !spheres_interact {
                continue;
            }
            for i in 0..s.len() {
                if wall.support_distance(&s.position[i]) < s.radius[i] + skin {
                    wall_candidates.push(((w as u32, s.key[i]), i as u32, w as u32));
                }
            }
        }
        wall_candidates.sort_unstable_by_key(|c| c.0);
        merge(
            &mut self.wall_slots,
            &mut self.wall_out,
            wall_candidates.len(),
            |k| wall_candidates[k],
            |_, w| (w.wall, w.key),
            |(wall, key), sphere, _| WallSlot {
                sphere,
                wall,
                key,
                state: ContactState::default(),
                dissipated: Dissipation::default(),
                work: 0.0,
            },
            |w, sphere, _| w.sphere = sphere,
            |w| ledger.contacts.close(&w.state, k, w.dissipated, w.work),
        );
        self.build_adjacency();
        // clone_from keeps the old allocation: a rebuild comes every few steps.
        self.built_sphere_pos.clone_from(&self.spheres.position);
        self.built_wall_pos = self.walls.iter().map(|w| w.position).collect();
        self.lists_stale = false;
        self.rebuilds += 1;
    }

    /// Each body's pair and wall slots, in slot order (the gather order).
    fn build_adjacency(&mut self) {
        let n_bodies = self.bodies.len();
        let body_of = |sphere: u32| self.spheres.body[sphere as usize];
        self.body_pairs = adjacency(
            n_bodies,
            self.pairs.ab.iter().enumerate().flat_map(|(k, &(a, b))| {
                [
                    (body_of(a), (k as u32) << 1),
                    (body_of(b), ((k as u32) << 1) | 1),
                ]
            }),
        );
        self.body_walls = adjacency(
            n_bodies,
            self.wall_slots
                .iter()
                .enumerate()
                .map(|(k, w)| (body_of(w.sphere), k as u32)),
        );
    }

    /// Sphere–sphere contact law over all candidate pairs; returns the largest overlap
    /// ratio and its slot.
    ///
    /// One pass over the candidates, a block at a time: it marks the pairs of the block that
    /// start touching, then evaluates the block's contacts kept in candidate order (all of
    /// them after a rebuild), their spheres still in the caches (a large packing's
    /// candidates do not stay there between two passes over all of them). A second pass
    /// evaluates the contacts opened since the last rebuild, those just marked included.
    fn pair_forces(&mut self) -> (f64, u64) {
        let (s, b, p, wake) = (&self.spheres, &self.bodies, &self.params, &self.wake);
        let dt = p.dt;
        let k_springs = p.contact.stiffness();
        // The law for candidate `k`, spheres `(i, j)`.
        let law = |state: &mut ContactState, out: &mut ContactOut, k: u32, (i, j): (u32, u32)| {
            let (i, j) = (i as usize, j as usize);
            let d = s.position[j] - s.position[i];
            let (ri, rj) = (s.radius[i], s.radius[j]);
            let rsum = ri + rj;
            let dist2 = d.norm_squared();
            if dist2 >= rsum * rsum {
                // Nothing for a contact already apart.
                return ((0.0, k as u64), state.release(out, dt));
            }
            let (ba, bb) = (s.body[i] as usize, s.body[j] as usize);
            let (sa, sb) = (b.asleep[ba], b.asleep[bb]);
            if sa && sb {
                // Both frozen: spring and force stay as they were.
                return ((0.0, k as u64), Dissipation::default());
            }
            let dist = dist2.sqrt();
            let n = d / dist;
            let un = rsum - dist;
            if sa != sb {
                // A body faster than the wake speed wakes the sleeper it touches.
                let (sleeper, awake) = if sa { (ba, bb) } else { (bb, ba) };
                if let Some(rule) = &p.sleep
                    && rule.wakes(&b.velocity[awake])
                {
                    wake.request(sleeper);
                }
            }
            if !state.has_props() {
                let m_eff = b.mass[ba] * b.mass[bb] / (b.mass[ba] + b.mass[bb]);
                state.props =
                    p.contact
                        .draw(p.seed, pair_identity(s.key[i], s.key[j]), false, m_eff);
            }
            let point = s.position[i] + n * (ri - 0.5 * un);
            let (wa, wb) = (b.angular_velocity[ba], b.angular_velocity[bb]);
            let va = b.velocity[ba] + wa.cross(&(point - b.position[ba]));
            let vb = b.velocity[bb] + wb.cross(&(point - b.position[bb]));
            let spin = 0.5 * (wa + wb).dot(&n);
            let law = state.evaluate(k_springs, n, un, vb - va, spin, dt);
            *out = ContactOut {
                force: law.force,
                point,
            };
            ((un / ri.min(rj), k as u64), law.dissipated)
        };
        // A run of contacts in order, with their candidates: the largest overlap ratio, and
        // what they dissipated into their book. The books are summed in order after both
        // passes: the same sum on any number of threads, without 16 bytes of books per
        // contact to stream every step.
        let run = |ab: &[(u32, u32)],
                   states: &mut [ContactState],
                   outs: &mut [ContactOut],
                   owners: &[u32],
                   book: &mut Dissipation| {
            let (mut worst, mut sum) = ((0.0, 0), Dissipation::default());
            for ((state, out), &k) in states.iter_mut().zip(outs).zip(owners) {
                let (ratio, dissipated) = law(state, out, k, ab[k as usize]);
                worst = max_ratio(worst, ratio);
                sum += dissipated;
            }
            *book = sum;
            worst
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
        let (worst, opening) = blocks
            .into_par_iter()
            .with_min_len(piece(PAIR_PIECE_BLOCKS))
            .enumerate()
            .map(|(block, (marks, states, outs, owners, book))| {
                let mut opening = 0usize;
                // Candidates without a contact that start touching get one (evaluated
                // after this pass); frozen pairs stay as they are. The distance of
                // every candidate, so that the rare branch is the only one (testing for
                // a contact first mispredicted for a third of them).
                for (n, c) in marks.iter_mut().enumerate() {
                    let (i, j) = ab[block * PAIR_BLOCK + n];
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
                // The block's contacts, their candidates' spheres still in the caches.
                let worst = run(ab, states, outs, owners, book);
                (worst, opening)
            })
            .reduce(|| ((0.0, 0), 0), |a, b| (max_ratio(a.0, b.0), a.1 + b.1));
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
            .map(|(states, outs, owners, book)| run(ab, states, outs, owners, book))
            .reduce(|| worst, max_ratio);
        for book in self.pairs.books.iter() {
            self.ledger.contacts.dissipated += *book;
        }
        worst
    }

    /// Sphere–wall contact law; the wall is the first partner.
    fn wall_forces(&mut self) -> (f64, u64) {
        let (s, b, p, walls) = (&self.spheres, &self.bodies, &self.params, &self.walls);
        let wake = &self.wake;
        let (dt, k_springs) = (p.dt, p.contact.stiffness());
        self.wall_slots
            .par_iter_mut()
            .zip(self.wall_out.par_iter_mut())
            .enumerate()
            .with_min_len(piece(WALL_PIECE))
            .map(|(k, (slot, out))| {
                let i = slot.sphere as usize;
                let wall = &walls[slot.wall as usize];
                let r = s.radius[i];
                let body = s.body[i] as usize;
                let moving = wall.velocity != Vector3::zeros();
                if b.asleep[body] && !moving {
                    // A frozen body on a wall at rest: nothing changes.
                    return (0.0, u64::MAX / 2 + k as u64);
                }
                let Some(touch) = wall.touch(&s.position[i], r) else {
                    slot.dissipated += slot.state.release(out, dt);
                    return (0.0, u64::MAX / 2 + k as u64);
                };
                if b.asleep[body] {
                    wake.request(body);
                }
                if !slot.state.has_props() {
                    slot.state.props = p.contact.draw(
                        p.seed,
                        wall_identity(slot.key, slot.wall),
                        true,
                        b.mass[body],
                    );
                }
                let n = touch.normal;
                let point = s.position[i] - n * (r - 0.5 * touch.overlap);
                let w = b.angular_velocity[body];
                let v = b.velocity[body] + w.cross(&(point - b.position[body]));
                let law = slot.state.evaluate(
                    k_springs,
                    n,
                    touch.overlap,
                    v - wall.velocity,
                    w.dot(&n) * 0.5,
                    dt,
                );
                slot.dissipated += law.dissipated;
                slot.work += law.force.dot(&wall.velocity) * dt;
                *out = ContactOut {
                    force: law.force,
                    point,
                };
                (touch.overlap / r, u64::MAX / 2 + k as u64)
            })
            .reduce(|| (0.0, u64::MAX / 2), max_ratio)
    }

    /// Gathers each body's contact forces in slot order, adds gravity and local damping, and
    /// advances it one leapfrog step. Returns the first body whose state became non-finite,
    /// and how many sleeping bodies woke.
    fn integrate(&mut self) -> (Option<usize>, u64) {
        let p = &self.params;
        let (dt, g, lambda, damp_in_flight) = (p.dt, p.gravity, p.local_damping, p.damp_in_flight);
        let (pairs, walls) = (&self.pairs, &self.wall_out);
        let (adj_p, adj_w) = (&self.body_pairs, &self.body_walls);
        let pp = self.potential.as_deref();
        let (sleep, wake) = (p.sleep, &self.wake);
        let b = &mut self.bodies;
        let (mass, inertia) = (&b.mass, &b.inertia);
        (
            b.position.par_iter_mut(),
            b.orientation.par_iter_mut(),
            b.velocity.par_iter_mut(),
            b.angular_momentum.par_iter_mut(),
            b.angular_velocity.par_iter_mut(),
            b.force.par_iter_mut(),
            b.kinetic_at_step.par_iter_mut(),
            b.damping_dissipated.par_iter_mut(),
            b.asleep.par_iter_mut(),
            b.calm_steps.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(piece(BODY_PIECE))
            .map(|(k, (x, q, v, l, w, f_net, kin, diss, asleep, calm))| {
                let mut woke = 0u64;
                if *asleep {
                    if !wake.take(k) {
                        *kin = 0.0;
                        return (None, 0);
                    }
                    *asleep = false;
                    *calm = 1;
                    woke = 1;
                }
                let mut f = Vector3::zeros();
                let mut t = Vector3::zeros();
                for &e in adj_p.of(k) {
                    // No branch per candidate: one apart reads a zero output.
                    let out = pairs.gather_out((e >> 1) as usize);
                    let sign = if e & 1 == 1 { 1.0 } else { -1.0 };
                    let fc = out.force * sign;
                    f += fc;
                    t += (out.point - *x).cross(&fc);
                }
                for &e in adj_w.of(k) {
                    let out = &walls[e as usize];
                    f += out.force;
                    t += (out.point - *x).cross(&out.force);
                }
                if let Some(pp) = pp {
                    let (fp, tp) = pp.gathered(k, x);
                    f += fp;
                    t += tp;
                }
                let m = mass[k];
                // Before gravity: a body with no contact force touches nothing.
                let damped = lambda > 0.0
                    && (damp_in_flight || f != Vector3::zeros() || t != Vector3::zeros());
                f += g * m;
                *f_net = f;
                let i = inertia[k];
                let isotropic = i.x == i.y && i.y == i.z;
                // An isotropic body needs no frame change: omega = L / I.
                let omega = |q: &UnitQuaternion<f64>, l: &Vector3<f64>| {
                    if isotropic {
                        *l / i.x
                    } else {
                        Bodies::omega_of(q, &i, l)
                    }
                };
                let (v_old, w_old) = (*v, *w);
                if damped {
                    // Cundall: -lambda |F| sign(v) per degree of freedom, v estimated at t.
                    let v_t = *v + f * (0.5 * dt / m);
                    let w_t = *w;
                    let fd = damp(&f, &v_t, lambda);
                    let td = damp(&t, &w_t, lambda);
                    let v_new = *v + (f + fd) * (dt / m);
                    let l_new = *l + (t + td) * dt;
                    let w_new = omega(q, &l_new);
                    *diss -= fd.dot(&(*v + v_new)) * 0.5 * dt + td.dot(&(*w + w_new)) * 0.5 * dt;
                    *v = v_new;
                    *l = l_new;
                } else {
                    *v += f * (dt / m);
                    *l += t * dt;
                }
                *x += *v * dt;
                *q = if isotropic {
                    UnitQuaternion::from_scaled_axis(*l * (dt / i.x)) * *q
                } else {
                    rotate_free(*q, l, &i, dt)
                };
                *w = omega(q, l);
                *kin = 0.5 * m * v_old.dot(v) + 0.5 * w_old.dot(l);
                if let Some(rule) = &sleep {
                    *calm = if is_calm(rule, v, w, l, m) {
                        calm.saturating_add(1)
                    } else {
                        0
                    };
                }
                let finite = x
                    .iter()
                    .chain(v.iter())
                    .chain(w.iter())
                    .all(|c| c.is_finite());
                ((!finite).then_some(k), woke)
            })
            .reduce(
                || (None, 0),
                |a, b| (a.0.min(b.0).or(a.0).or(b.0), a.1 + b.1),
            )
    }

    /// The energy gained beyond the balance, the energy scale it is judged against (peak
    /// mechanical energy, dissipated energy and the walls' work) and the mechanical energy
    /// now, J.
    fn energy_error_and_scale(&self) -> (f64, f64, f64) {
        let e = self.energy();
        let mechanical = e.kinetic() + e.elastic;
        let peak = self.ledger.peak_mechanical.max(mechanical);
        (
            e.error,
            peak + e.dissipated() + e.wall_work.abs(),
            mechanical,
        )
    }

    /// The energy-balance error now as a fraction of its scale (what the stability check
    /// compares with `energy_growth_tolerance`; negative when energy went missing).
    pub fn energy_error_fraction(&self) -> f64 {
        let (error, scale, _) = self.energy_error_and_scale();
        if scale > 0.0 { error / scale } else { 0.0 }
    }

    /// The largest overlap seen so far, as a fraction of the smaller radius.
    pub fn peak_overlap_fraction(&self) -> f64 {
        self.ledger.peak_overlap
    }

    fn check_energy(&mut self) -> Result<(), Unstable> {
        let (error, scale, mechanical) = self.energy_error_and_scale();
        self.ledger.peak_mechanical = self.ledger.peak_mechanical.max(mechanical);
        if error > self.params.energy_growth_tolerance * scale && error > 0.0 {
            return Err(self.unstable(format!(
                "energy grew {error:.3e} J beyond the balance (energy scale {scale:.3e} J)"
            )));
        }
        Ok(())
    }

    /// The energy ledger now (sums in body and slot order: deterministic).
    pub fn energy(&self) -> EnergyReport {
        let b = &self.bodies;
        let mut r = EnergyReport::default();
        for k in 0..b.len() {
            r.kinetic_translational += 0.5 * b.mass[k] * b.velocity[k].norm_squared();
            r.kinetic_rotational += 0.5 * b.angular_velocity[k].dot(&b.angular_momentum[k]);
            r.kinetic_at_step += b.kinetic_at_step[k];
            r.gravitational -= b.mass[k] * self.params.gravity.dot(&b.position[k]);
            r.dissipated_damping += b.damping_dissipated[k];
        }
        let k = self.params.contact.stiffness();
        for state in &self.pairs.state {
            r.add_springs(state, k);
        }
        for slot in &self.wall_slots {
            r.add_springs(&slot.state, k);
            r.add_books(slot.dissipated, slot.work);
        }
        if let Some(pp) = &self.potential {
            pp.add_energy(&mut r, k);
        }
        self.ledger.complete(&mut r);
        r
    }

    /// Mean net force on the bodies over the mean contact force (YADE's unbalanced force).
    pub fn unbalanced_force(&self) -> f64 {
        let n = self.bodies.len();
        if n == 0 {
            return 0.0;
        }
        let mean_net = self.bodies.force.iter().map(|f| f.norm()).sum::<f64>() / n as f64;
        let (mut sum, mut count) = (0.0, 0usize);
        for v in self.contacts() {
            sum += v.force_on_a.norm();
            count += 1;
        }
        if count == 0 || sum == 0.0 {
            return f64::INFINITY;
        }
        mean_net / (sum / count as f64)
    }

    /// The touching contacts with their forces (pairs in key order, then walls).
    pub fn contacts(&self) -> impl Iterator<Item = ContactView> + '_ {
        let s = &self.spheres;
        let springs = self.params.contact.stiffness();
        let pp = &self.pairs;
        let pairs = (0..pp.len()).filter_map(move |k| {
            let c = pp.contact[k] as usize;
            let state = pp.state_of(k).filter(|state| state.touching())?;
            let (out, (a, b)) = (&pp.out[c], pp.ab[k]);
            Some(ContactView {
                body_a: s.body[a as usize] as usize,
                member_a: s.member[a as usize],
                other: Partner::Body {
                    index: s.body[b as usize] as usize,
                    member: s.member[b as usize],
                },
                point: out.point,
                force_on_a: -out.force,
                overlap: state.overlap(),
                normal_force: state.normal_force(springs),
            })
        });
        let walls = self
            .wall_slots
            .iter()
            .zip(&self.wall_out)
            .filter(|(w, _)| w.state.touching())
            .map(move |(w, out)| ContactView {
                body_a: s.body[w.sphere as usize] as usize,
                member_a: s.member[w.sphere as usize],
                other: Partner::Wall(w.wall as usize),
                point: out.point,
                force_on_a: out.force,
                overlap: w.state.overlap(),
                normal_force: w.state.normal_force(springs),
            });
        pairs
            .chain(walls)
            .chain(self.potential.iter().flat_map(move |pp| pp.views(springs)))
    }

    /// Number of candidate pairs in the broad-phase list (for the benchmark's statistics).
    pub fn candidate_pair_count(&self) -> usize {
        self.pairs.len() + self.potential.as_ref().map_or(0, |pp| pp.candidate_count())
    }
}

fn max_ratio(a: (f64, u64), b: (f64, u64)) -> (f64, u64) {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}

/// Cundall's damping force for a generalised force `f` and velocity `v`.
#[inline]
fn damp(f: &Vector3<f64>, v: &Vector3<f64>, lambda: f64) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        let s = if v[i] > 0.0 {
            1.0
        } else if v[i] < 0.0 {
            -1.0
        } else {
            0.0
        };
        -lambda * f[i].abs() * s
    })
}

/// Torque-free rotation of a body with distinct principal moments over `dt`: a symmetric
/// splitting into exact rotations about the principal axes (Dullweber, Leimkuhler &
/// McLachlan 1997), which keeps the world angular momentum exactly and the energy without drift.
fn rotate_free(
    q: UnitQuaternion<f64>,
    l: &Vector3<f64>,
    inertia: &Vector3<f64>,
    dt: f64,
) -> UnitQuaternion<f64> {
    let mut q = q;
    for (axis, h) in [(0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)] {
        let lb = q.inverse_transform_vector(l);
        let theta = h * dt * lb[axis] / inertia[axis];
        let rot = UnitQuaternion::from_axis_angle(&Vector3::ith_axis(axis), theta);
        q *= rot;
    }
    q.renormalize();
    q
}

/// Adjacency lists from `(owner, entry)` pairs, entries kept in their given order.
fn adjacency(n: usize, items: impl Iterator<Item = (u32, u32)> + Clone) -> Adjacency {
    let (start, entries) = csr(n, items);
    Adjacency { start, entries }
}

/// A small scene for the kernel's tests: 300 grains on a jittered lattice in an open box,
/// about to fall and settle.
#[cfg(test)]
pub(crate) fn lattice_box(seed: u64) -> World {
    use crate::dem::packing_scene::{Lattice, RHO, packing_params};
    let mut w = World::new(packing_params(seed), vec![ClumpTemplate::jgs_tetra()]);
    for wall in super::walls::open_box(0.05) {
        w.add_wall(wall);
    }
    Lattice {
        per_side: 4,
        spacing: 2.05 * 5e-3,
        z0: 0.001,
        jitter: 2e-4,
        speed: 0.0,
    }
    .fill(&mut w, 300, RHO, seed);
    w
}
