//! A world's state (clumps or potential particles) saved as bytes and restored into a world
//! built the same way (the same params, templates or grains, and walls: the caller's to
//! build), which then goes on bit for bit as the saved one would have: what a benchmark
//! needs to time a settled packing again without settling it again (12–19 minutes for
//! 50,000 grains), and a run to go on from a checkpoint.
//!
//! Saved: the step and time, every per-body column, the walls' positions and velocities,
//! the energy books, every sphere-pair contact (by its spheres' keys) with its state and
//! output in the order of the contact arrays (parted ones too, and which of them are in
//! candidate order: the contact pass sums its blocks' dissipation in that order), the wall contacts (by wall and key) that touch or keep books of their own,
//! and the list state: the rebuild count (which also places a large world in its
//! renumbering cycle), whether the lists are due, and the spheres' and walls' positions
//! at the last rebuild, from which the restore builds the same candidate lists again, so
//! the next rebuild comes at the same step; for potential particles, their contact set as
//! it stands (`potential::model::saved`); the sleep counters. Not saved: wall contacts
//! parted since the last rebuild that keep no books (their properties are drawn again from
//! the seed if they touch again); the stage times, which start again.

use super::{Ledger, World, pair_r_eff};
use crate::codec::{Reader, Writer};
use crate::dem::contact::ContactOut;
use crate::dem::contact::linear::{ContactState, Dissipation};
use crate::dem::potential::PotentialModel;
use nalgebra::Vector3;
use std::collections::HashMap;

const MAGIC: &[u8; 8] = b"AORWRLD\0";
/// Bump when the layout below changes. 2: the largest overlap seen is kept; 3: the list
/// state; 4: the sleep counters, every pair contact in its order.
pub const STATE_VERSION: u32 = 4;

/// The energy books' values, in the file's order (the baseline apart: it may be unset).
fn books(l: &mut Ledger) -> [&mut f64; 9] {
    let c = &mut l.contacts;
    [
        &mut c.dissipated.normal,
        &mut c.dissipated.friction,
        &mut c.wall_work,
        &mut c.elastic,
        &mut l.closed_damping,
        &mut l.removed,
        &mut l.slept,
        &mut l.peak_mechanical,
        &mut l.peak_overlap,
    ]
}

impl World {
    /// The world's state as bytes (see the module note). A world changed since its last step
    /// (bodies added or removed) is refused.
    pub fn save_state(&self) -> Result<Vec<u8>, String> {
        if self.layout_dirty {
            return Err("the world has changed since its last step: step it first".into());
        }
        let mut w = Writer::default();
        w.header(MAGIC, STATE_VERSION);
        w.u64(self.step);
        w.f64(self.time);
        w.u32(self.next_uid);
        let mut ledger = self.ledger.clone();
        books(&mut ledger).into_iter().for_each(|v| w.f64(*v));
        w.u32(ledger.baseline.is_some() as u32);
        w.f64(ledger.baseline.unwrap_or(0.0));

        put_bodies(&mut w, &self.bodies);
        w.u64(self.walls.len() as u64);
        for wall in &self.walls {
            w.vec3(&wall.position);
            w.vec3(&wall.velocity);
            w.u32(wall.active as u32);
        }

        self.put_contacts(&mut w);
        w.u64(self.rebuilds);
        w.u32(self.lists_stale as u32);
        w.u64(self.built_sphere_pos.len() as u64);
        self.built_sphere_pos.iter().for_each(|p| w.vec3(p));
        w.u64(self.built_wall_pos.len() as u64);
        self.built_wall_pos.iter().for_each(|p| w.vec3(p));
        let s = &self.sleep_stats;
        [s.asleep_body_steps, s.body_steps, s.fell_asleep, s.woken]
            .into_iter()
            .for_each(|v| w.u64(v));
        w.u32(self.potential.is_some() as u32);
        if let Some(pm) = &self.potential {
            pm.save(&mut w, self.params.contact.stiffness());
        }
        Ok(w.bytes)
    }

    /// Every sphere-pair contact and the wall contacts that keep books (see the module note).
    fn put_contacts(&self, w: &mut Writer) {
        let (law, radius) = (self.params.contact.law(), &self.spheres.radius);
        // Every sphere-pair contact in its order, parted ones too: the contact pass sums
        // what its blocks dissipate in that order.
        let (p, key) = (&self.pairs, &self.spheres.key);
        let (owner, ordered) = p.layout();
        w.u64(owner.len() as u64);
        for (c, &k) in owner.iter().enumerate() {
            let (a, b) = p.ab[k as usize];
            w.u64(key[a as usize]);
            w.u64(key[b as usize]);
            let force = p.state[c].normal_force(&law, false, pair_r_eff(radius, (a, b)));
            p.state[c].write(w, force);
            p.out[c].write(w);
        }
        w.u64(ordered as u64);

        // A wall contact keeps its own books while it is listed, parted or not.
        let walls = &self.sphere_walls;
        let slots: Vec<usize> = (0..walls.len())
            .filter(|&k| {
                let s = &walls.slots[k];
                s.state.touching() || s.dissipated != Dissipation::default() || s.work != 0.0
            })
            .collect();
        w.u64(slots.len() as u64);
        for &k in &slots {
            let s = &walls.slots[k];
            w.u32(s.b);
            w.u64(s.key.1);
            let force = s.state.normal_force(&law, true, radius[s.a as usize]);
            s.state.write(w, force);
            s.dissipated.write(w);
            w.f64(s.work);
            walls.out[k].write(w);
        }
    }

    /// Restores a state [`Self::save_state`] gave into this world, which must be built the
    /// same way (params, templates or potential grains, walls) and hold no bodies yet.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        if !self.bodies.is_empty() {
            return Err("a state is restored into an empty world only".into());
        }
        // Everything is read and checked before the world changes.
        let saved = self.read_saved(bytes)?;
        self.install_saved(saved)
    }

    fn read_saved(&self, bytes: &[u8]) -> Result<Saved, String> {
        let mut r = Reader::new(bytes);
        r.header(MAGIC, STATE_VERSION, "a saved world")?;
        let (step, time, next_uid) = (r.u64()?, r.f64()?, r.u32()?);
        let mut ledger = Ledger::default();
        for v in books(&mut ledger) {
            *v = r.f64()?;
        }
        let (has_baseline, baseline) = (r.u32()? == 1, r.f64()?);
        ledger.baseline = has_baseline.then_some(baseline);
        let bodies = read_bodies(&mut r, self.templates.len())?;
        let n_walls = r.count(8 * 6 + 4)?;
        if n_walls != self.walls.len() {
            return Err(format!(
                "the saved world has {n_walls} walls, this one {}",
                self.walls.len()
            ));
        }
        let walls: Vec<(Vector3<f64>, Vector3<f64>, bool)> = (0..n_walls)
            .map(|_| Ok((r.vec3()?, r.vec3()?, r.u32()? == 1)))
            .collect::<Result<_, String>>()?;
        let contacts = read_contacts(&mut r)?;
        let (rebuilds, stale) = (r.u64()?, r.u32()? == 1);
        let n_built = r.count(8 * 3)?;
        let built_spheres: Vec<Vector3<f64>> =
            (0..n_built).map(|_| r.vec3()).collect::<Result<_, _>>()?;
        let n_built_walls = r.count(8 * 3)?;
        let built_walls: Vec<Vector3<f64>> = (0..n_built_walls)
            .map(|_| r.vec3())
            .collect::<Result<_, _>>()?;
        let sleep_stats = super::SleepStats {
            asleep_body_steps: r.u64()?,
            body_steps: r.u64()?,
            fell_asleep: r.u64()?,
            woken: r.u64()?,
            asleep_now: 0,
        };
        let potential = self.read_potential(&mut r, bodies.uid.len(), n_walls)?;
        r.finish("the potential particles' contacts")?;
        Ok(Saved {
            step,
            time,
            next_uid,
            ledger,
            bodies,
            walls,
            contacts,
            rebuilds,
            stale,
            built_spheres,
            built_walls,
            sleep_stats,
            potential,
        })
    }

    /// The potential particles' contact set, into a copy of this world's (which must be of
    /// the same kind as the saved one).
    fn read_potential(
        &self,
        r: &mut Reader,
        bodies: usize,
        walls: usize,
    ) -> Result<Option<Box<PotentialModel>>, String> {
        let saved_potential = r.u32()? == 1;
        let mut potential = self.potential.clone();
        match (&mut potential, saved_potential) {
            (Some(pp), true) => pp.restore(r, bodies, walls)?,
            (None, false) => {}
            (Some(_), false) => {
                return Err(
                    "the state is of a clump world; this one holds potential particles".into(),
                );
            }
            (None, true) => {
                return Err(
                    "the state is of a potential-particle world; this one holds clumps".into(),
                );
            }
        }
        Ok(potential)
    }

    fn install_saved(&mut self, saved: Saved) -> Result<(), String> {
        for (wall, (position, velocity, active)) in self.walls.iter_mut().zip(saved.walls) {
            (wall.position, wall.velocity, wall.active) = (position, velocity, active);
        }
        self.bodies = saved.bodies;
        (self.step, self.time, self.next_uid) = (saved.step, saved.time, saved.next_uid);
        self.ledger = saved.ledger;
        self.layout_dirty = true;
        self.refresh_layout();
        let (built_spheres, built_walls) = (saved.built_spheres, saved.built_walls);
        if built_spheres.len() != self.spheres.len() || built_walls.len() != self.walls.len() {
            return Err(format!(
                "the saved lists were built for {} spheres and {} walls; the world has {} and {}",
                built_spheres.len(),
                built_walls.len(),
                self.spheres.len(),
                self.walls.len()
            ));
        }
        // The lists as the saved world built them: from its positions at that rebuild.
        let now: Vec<Vector3<f64>> = self.walls.iter().map(|w| w.position).collect();
        for (wall, p) in self.walls.iter_mut().zip(&built_walls) {
            wall.position = *p;
        }
        self.spheres.position = built_spheres;
        self.build_lists();
        for (wall, p) in self.walls.iter_mut().zip(now) {
            wall.position = p;
        }
        self.update_spheres();
        (self.rebuilds, self.lists_stale) = (saved.rebuilds, saved.stale);
        self.sleep_stats = saved.sleep_stats;
        self.potential = saved.potential;
        self.install_contacts(saved.contacts)
    }

    /// The saved contacts into the rebuilt lists: each pair contact to its candidate, each
    /// wall contact to its slot.
    fn install_contacts(&mut self, contacts: SavedContacts) -> Result<(), String> {
        let key = &self.spheres.key;
        let candidate: HashMap<(u64, u64), u32> = (self.pairs.ab.iter().enumerate())
            .map(|(k, &(a, b))| ((key[a as usize], key[b as usize]), k as u32))
            .collect();
        let pairs = contacts
            .pairs
            .into_iter()
            .map(|((a, b), state, out)| match candidate.get(&(a, b)) {
                Some(&k) => Ok((k, state, out)),
                None => Err(format!(
                    "the contact of spheres {a:#x} and {b:#x} is not a candidate of the restored world"
                )),
            })
            .collect::<Result<Vec<_>, String>>()?;
        self.pairs.install_layout(pairs, contacts.ordered)?;
        let mut slots = contacts.walls;
        let walls = &mut self.sphere_walls;
        for (slot, slot_out) in walls.slots.iter_mut().zip(walls.out.iter_mut()) {
            if let Some((state, dissipated, work, out)) = slots.remove(&slot.key) {
                (slot.state, slot.dissipated, slot.work) = (state, dissipated, work);
                *slot_out = out;
            }
        }
        // A parted wall contact that is no longer a candidate closes, as at a rebuild (in
        // the order of the lists: the same sums on every restore).
        let mut left: Vec<_> = slots.into_iter().collect();
        left.sort_unstable_by_key(|(id, _)| *id);
        for ((wall, key), (state, dissipated, work, _)) in left {
            if state.touching() {
                return Err(format!(
                    "the contact of sphere {key:#x} with wall {wall} is not a candidate of the restored world"
                ));
            }
            // Parted: its springs hold nothing.
            self.ledger.contacts.close(0.0, dissipated, work);
        }
        Ok(())
    }
}

/// A saved state as read, before it goes into the world.
struct Saved {
    step: u64,
    time: f64,
    next_uid: u32,
    ledger: Ledger,
    bodies: super::Bodies,
    walls: Vec<(Vector3<f64>, Vector3<f64>, bool)>,
    contacts: SavedContacts,
    rebuilds: u64,
    stale: bool,
    built_spheres: Vec<Vector3<f64>>,
    built_walls: Vec<Vector3<f64>>,
    sleep_stats: super::SleepStats,
    potential: Option<Box<PotentialModel>>,
}

/// Every per-body column, body by body.
fn put_bodies(w: &mut Writer, b: &super::Bodies) {
    w.u64(b.len() as u64);
    for k in 0..b.len() {
        w.u32(b.uid[k]);
        w.u32(b.template[k]);
        w.vec3(&b.position[k]);
        w.quat(&b.orientation[k]);
        for v in [
            &b.velocity[k],
            &b.angular_momentum[k],
            &b.angular_velocity[k],
            &b.inertia[k],
            &b.force[k],
        ] {
            w.vec3(v);
        }
        w.f64(b.mass[k]);
        w.f64(b.kinetic_at_step[k]);
        w.f64(b.damping_dissipated[k]);
        w.u32(b.asleep[k] as u32);
        w.u32(b.calm_steps[k]);
    }
}

/// A wall contact's state, books, work and output, by (wall, sphere key).
type WallContact = (ContactState, Dissipation, f64, ContactOut);

struct SavedContacts {
    /// Sphere-pair contacts by their spheres' keys, in the contact arrays' order.
    pairs: Vec<((u64, u64), ContactState, ContactOut)>,
    /// How many of them are in candidate order.
    ordered: usize,
    walls: HashMap<(u32, u64), WallContact>,
}

fn read_bodies(r: &mut Reader, templates: usize) -> Result<super::Bodies, String> {
    let n = r.count(4 * 2 + 8 * 25 + 4 * 2)?;
    let mut b = super::Bodies::default();
    for _ in 0..n {
        b.uid.push(r.u32()?);
        let t = r.u32()?;
        if t as usize >= templates {
            return Err(format!("a body of template {t}; the world has {templates}"));
        }
        b.template.push(t);
        b.position.push(r.vec3()?);
        b.orientation.push(r.quat()?);
        b.velocity.push(r.vec3()?);
        b.angular_momentum.push(r.vec3()?);
        b.angular_velocity.push(r.vec3()?);
        b.inertia.push(r.vec3()?);
        b.force.push(r.vec3()?);
        b.mass.push(r.f64()?);
        b.kinetic_at_step.push(r.f64()?);
        b.damping_dissipated.push(r.f64()?);
        b.asleep.push(r.u32()? == 1);
        b.calm_steps.push(r.u32()?);
    }
    Ok(b)
}

fn read_contacts(r: &mut Reader) -> Result<SavedContacts, String> {
    let n_pairs = r.count(8 * 2 + 8 * 10 + 8 * 6)?;
    let pairs = (0..n_pairs)
        .map(|_| {
            let keys = (r.u64()?, r.u64()?);
            Ok((keys, ContactState::read(r)?, ContactOut::read(r)?))
        })
        .collect::<Result<_, String>>()?;
    let ordered = r.u64()? as usize;
    let n_slots = r.count(4 + 8 + 8 * 10 + 8 * 3 + 8 * 6)?;
    let mut walls = HashMap::with_capacity(n_slots);
    for _ in 0..n_slots {
        let id = (r.u32()?, r.u64()?);
        let state = ContactState::read(r)?;
        let dissipated = Dissipation::read(r)?;
        let work = r.f64()?;
        walls.insert(id, (state, dissipated, work, ContactOut::read(r)?));
    }
    Ok(SavedContacts {
        pairs,
        ordered,
        walls,
    })
}

#[cfg(test)]
mod tests;
