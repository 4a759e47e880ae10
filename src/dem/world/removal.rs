//! Lost grains leave the contact lists at once: their spheres and every slot that names
//! them are dropped and the rest renumbered in place, in the lists' order, without a new
//! broad phase (a rebuild per removal would be a thousand rebuilds in a plane-strain run).

use super::{World, pair_r_eff, wall_law};
use crate::dem::bodies::{renumber, retain_by};
use crate::dem::contact::linear::Dissipation;

impl World {
    /// Keeps the bodies with `keep[k]`: bodies, spheres, pair and wall slots and the
    /// positions the lists were built at, all in their order. A dropped slot's dissipation
    /// and spring energy are booked as a rebuild would book them.
    pub(super) fn drop_from_lists(&mut self, keep: &[bool]) {
        let sphere_keep: Vec<bool> = self
            .spheres
            .body
            .iter()
            .map(|&k| keep[k as usize])
            .collect();
        let new_body = renumber(keep);
        let new_sphere = renumber(&sphere_keep);
        self.bodies.retain(keep);

        let (ledger, law) = (&mut self.ledger, self.params.contact.law());
        let radius = &self.spheres.radius;
        self.pairs.retain(&sphere_keep, &new_sphere, |p, ab| {
            let elastic = p.elastic_energy(&law, false, pair_r_eff(radius, ab));
            ledger.contacts.close(elastic, Dissipation::default(), 0.0)
        });

        let walls = &mut self.sphere_walls;
        let wall_keep: Vec<bool> = walls
            .slots
            .iter()
            .map(|w| sphere_keep[w.a as usize])
            .collect();
        {
            let law = wall_law(law, radius);
            for (w, _) in walls.slots.iter().zip(&wall_keep).filter(|(_, k)| !**k) {
                let elastic = law.elastic(w);
                self.ledger.contacts.close(elastic, w.dissipated, w.work);
            }
        }
        retain_by(&mut walls.slots, &wall_keep);
        retain_by(&mut walls.out, &wall_keep);
        for w in &mut walls.slots {
            w.a = new_sphere[w.a as usize];
        }
        // The spheres last: the dropped contacts' springs read their radii.
        self.spheres.retain(&sphere_keep, &new_body);
        self.find_r_min();
        if self.built_sphere_pos.len() == sphere_keep.len() {
            retain_by(&mut self.built_sphere_pos, &sphere_keep);
        }
        self.index_bodies();
    }
}
