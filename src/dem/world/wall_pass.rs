//! The sphere–wall contacts' pass: per slot, the sphere–wall geometry, then the one contact
//! law, with the wall as the first partner; each contact keeps its own books (what it
//! dissipated, the work its wall did).

use super::World;
use crate::dem::contact::ContactId;
use crate::dem::contact::geometry::sphere_wall;
use crate::dem::contact::id::Worst;
use crate::dem::contact::law::{Motion, against_wall, draw_once};
use crate::dem::material::wall_identity;
use crate::dem::split::{WALL_PIECE, piece};
use nalgebra::Vector3;
use rayon::prelude::*;

impl World {
    /// The contact law over all sphere–wall candidates; returns the largest overlap ratio
    /// and where.
    pub(super) fn sphere_wall_pass(&mut self) -> Worst {
        let (s, b, p, walls) = (&self.spheres, &self.bodies, &self.params, &self.walls);
        let wake = &self.wake;
        let (dt, springs) = (p.dt, p.contact.stiffness());
        let store = &mut self.sphere_walls;
        (store.slots.par_iter_mut())
            .zip(store.out.par_iter_mut())
            .enumerate()
            .with_min_len(piece(WALL_PIECE))
            .map(|(k, (slot, out))| {
                let none = Worst::none(ContactId::SphereWall(k as u32));
                let i = slot.a as usize;
                let wall = &walls[slot.b as usize];
                let r = s.radius[i];
                let body = s.body[i] as usize;
                let moving = wall.velocity != Vector3::zeros();
                if b.asleep[body] && !moving {
                    // A frozen body on a wall at rest: nothing changes.
                    return none;
                }
                let Some(g) = sphere_wall(wall, &s.position[i], r) else {
                    slot.dissipated += slot.state.release(out, dt);
                    return none;
                };
                if b.asleep[body] {
                    wake.request(body);
                }
                let identity = wall_identity(slot.key.1, slot.b);
                draw_once(&mut slot.state, p, identity, true, || b.mass[body]);
                let motion = Motion::of(b, body);
                let (o, dissipated) =
                    against_wall(&mut slot.state, springs, &g, &motion, &wall.velocity, dt);
                slot.dissipated += dissipated;
                slot.work += o.force.dot(&wall.velocity) * dt;
                *out = o;
                Worst {
                    ratio: g.overlap / r,
                    at: none.at,
                }
            })
            .reduce(|| Worst::none(ContactId::SphereWall(0)), Worst::max)
    }
}
