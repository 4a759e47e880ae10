//! The sphere–wall contacts' pass: per slot, the sphere–wall geometry, then the one contact
//! law, with the wall as the first partner; each contact keeps its own books (what it
//! dissipated, the work its wall did).

use super::WallSlot;
use super::World;
use crate::dem::contact::evaluate::{Partners, evaluate};
use crate::dem::contact::geometry::sphere_wall;
use crate::dem::contact::id::Worst;
use crate::dem::contact::law::{Law, with_law};
use crate::dem::contact::{ContactId, ContactOut};
use crate::dem::split::{WALL_PIECE, piece};
use nalgebra::Vector3;

impl World {
    /// The contact law over all sphere–wall candidates; returns the largest overlap ratio
    /// and where.
    pub(super) fn sphere_wall_pass(&mut self) -> Worst {
        with_law!(self.params.contact.law(), law => self.sphere_wall_pass_with(law))
    }

    fn sphere_wall_pass_with<L: Law>(&mut self, law: L) -> Worst {
        let (s, b, p, walls) = (&self.spheres, &self.bodies, &self.params, &self.walls);
        let wake = &self.wake;
        let contact = |slot: &mut WallSlot, out: &mut ContactOut| {
            let i = slot.a as usize;
            let wall = &walls[slot.b as usize];
            let r = s.radius[i];
            let body = s.body[i] as usize;
            let moving = wall.velocity != Vector3::zeros();
            if b.asleep[body] && !moving {
                // A frozen body on a wall at rest: nothing changes.
                return (0.0, ());
            }
            let Some(g) = sphere_wall(wall, &s.position[i], r) else {
                slot.dissipated += slot.state.release(out, p.dt);
                return (0.0, ());
            };
            if b.asleep[body] {
                wake.request(body);
            }
            let partners = Partners::Wall {
                body,
                key: slot.key.1,
                index: slot.b,
                velocity: &wall.velocity,
            };
            let e = evaluate(p, b, &law, &mut slot.state, out, &g, partners, r, r);
            slot.book(&e);
            (e.ratio, ())
        };
        let at = ContactId::SphereWall;
        self.sphere_walls
            .pass(piece(WALL_PIECE), at, contact, |_, _| ())
            .0
    }
}
