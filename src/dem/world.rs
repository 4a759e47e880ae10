//! The simulated world: its bodies, walls and contact stores, built and changed only
//! through methods that keep them consistent, and its time step as a list of stages
//! (`step`; ARCHITECTURE.md): broad phase (`broad`) → per contact store, geometry then the
//! one contact law (`sphere_pass`, `wall_pass`, the potential model's pass) → the one
//! gather and the integration (`integrate`) → sleep (`sleep`) → member poses → checks
//! (`checks`).
//!
//! Determinism: every contact's force goes into its own slot; bodies gather their slots in
//! a fixed order (`contact::gather`), so floating-point sums never depend on the thread
//! count.

use super::bodies::{Bodies, Spheres};
use super::contact::ContactId;
use super::contact::id::Worst;
use super::contact::law::{ContactLaw, effective_radius};
use super::contact::list::{KeyedContacts, Slot, StoreLaw};
use super::contact::material::ContactModel;
use super::energy::Ledger;
use super::potential::{DetectionStats, PassCounters, PotentialGrain, PotentialModel};
use super::shape::ClumpTemplate;
use super::walls::Wall;
use nalgebra::{UnitQuaternion, Vector3};

mod broad;
mod checks;
mod integrate;
mod order;
mod pairs;
mod removal;
mod saved;
mod sleep;
mod sphere_pass;
mod step;
mod views;
mod wall_pass;

pub use super::contact::{ContactView, Partner};
pub use super::params::Params;
pub use saved::STATE_VERSION;
pub use sleep::{SLEEP_PASS_INTERVAL, SleepRule, SleepStats, is_calm};
pub use step::StageTimes;

use pairs::SpherePairs;
use sleep::WakeFlags;

/// The sphere–wall contacts: keyed by `(wall, sphere key)`.
type SphereWalls = KeyedContacts<(u32, u64)>;
/// One sphere–wall contact: keyed by wall and sphere key.
type WallSlot = Slot<(u32, u64), ()>;

/// The sphere–wall store's law outside the step: a wall contact's effective radius is its
/// sphere's.
fn wall_law(law: ContactLaw, radius: &[f64]) -> StoreLaw<impl Fn(u32, u32) -> f64 + '_> {
    StoreLaw {
        law,
        wall: true,
        r_eff: move |a, _| radius[a as usize],
    }
}

/// The effective radius of the sphere pair `(a, b)`.
fn pair_r_eff(radius: &[f64], (a, b): (u32, u32)) -> f64 {
    effective_radius(radius[a as usize], radius[b as usize])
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
    sphere_walls: SphereWalls,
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
    /// The potential particles' shape model; `None` for a clump world (see
    /// `potential::model`).
    potential: Option<Box<PotentialModel>>,
    wake: WakeFlags,
    sleep_stats: SleepStats,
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
            sphere_walls: SphereWalls::default(),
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
    /// its bodies meet through the potential particles' contact stores instead of sphere
    /// pairs.
    pub fn potential(params: Params, grains: Vec<PotentialGrain>) -> Self {
        let templates = grains.iter().map(|g| g.template.clone()).collect();
        let mut world = Self::new(params, templates);
        world.potential = Some(Box::new(PotentialModel::new(grains)));
        world
    }

    /// Detection counters of a potential-particle world (`None` for clumps).
    pub fn potential_stats(&self) -> Option<DetectionStats> {
        self.potential.as_ref().map(|p| p.stats())
    }

    /// The benchmark's counters of the potential particles' contact pass since the last
    /// [`World::reset_stage_times`] (`None` for clumps): diagnostics, in no result.
    pub fn potential_counters(&self) -> Option<PassCounters> {
        self.potential.as_ref().map(|p| p.counters())
    }

    /// Times every minimax solve of a potential-particle world (two clock reads a solve,
    /// into [`PassCounters::solver_ns`]); off when built. Nothing else changes.
    pub fn set_potential_clock(&mut self, on: bool) {
        if let Some(p) = &mut self.potential {
            p.set_clock(on);
        }
    }

    /// How the potential particles' contacts are solved from the next step on (nothing
    /// changes in a clump world).
    pub fn set_potential_solver(&mut self, solver: crate::dem::potential::Solver) {
        self.params.potential_solver = solver;
    }

    /// The potential particles' broad phase: their lists rebuilt when due (nothing in a
    /// clump world).
    fn potential_broad_phase(&mut self) {
        if let Some(pm) = &mut self.potential {
            pm.rebuild_if_due(&self.bodies, &self.walls, &self.params);
        }
    }

    /// The potential particles' contact pass (nothing in a clump world).
    fn potential_pass(&mut self) -> Worst {
        match &mut self.potential {
            Some(pm) => pm.contact_pass(&self.bodies, &self.walls, &self.params),
            None => Worst::none(ContactId::PotentialPair(0)),
        }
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
        self.sphere_walls.redraw_properties();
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

    /// The broad phase's cell grid over the member spheres as they are now, counted (the
    /// benchmark's statistics; the lists are not touched).
    pub fn cell_counts(&mut self) -> super::neighbors::CellCounts {
        self.refresh_layout();
        let skin = self.skin();
        super::neighbors::cell_counts(&self.spheres.position, &self.spheres.radius, skin)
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
