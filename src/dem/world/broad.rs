//! The broad phase: member-sphere poses from body poses, and the candidate lists, rebuilt
//! once a sphere has moved half the skin (or a wall's support surface has moved), with the
//! persistent contact state merged by key.

use super::{World, pair_r_eff, wall_law};
use crate::dem::bodies::Spheres;
use crate::dem::contact::linear::Dissipation;
use crate::dem::neighbors::candidate_pairs;
use crate::dem::split::{POSE_PIECE, piece};
use crate::dem::walls::Wall;
use nalgebra::Vector3;
use rayon::prelude::*;

impl World {
    /// The member spheres of every body, after bodies came or went.
    pub(super) fn refresh_layout(&mut self) {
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
    pub(super) fn update_spheres(&mut self) {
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

    pub(super) fn skin(&self) -> f64 {
        let r_min = self.r_min;
        self.params.skin_fraction * if r_min.is_finite() { r_min } else { 0.0 }
    }

    /// Called whenever spheres come or go.
    pub(super) fn find_r_min(&mut self) {
        self.r_min = (self.spheres.radius.iter().copied()).fold(f64::INFINITY, f64::min);
    }

    /// The broad phase, when stale: the member spheres of bodies added or removed, then
    /// the candidate lists of every contact store (contact state carried over by key).
    pub(super) fn broad_phase(&mut self) {
        self.refresh_layout();
        if self.lists_stale {
            self.rebuild_lists();
        }
    }

    /// Broad phase and wall candidates; contact state is carried over by key.
    pub(super) fn rebuild_lists(&mut self) {
        // Potential particles meet through their own stores; their tracking spheres never
        // touch.
        if let Some(pm) = &mut self.potential {
            let skin = pm.skin_for(self.params.skin_fraction);
            let k = self.params.contact.stiffness();
            pm.rebuild(&self.bodies, &self.walls, skin, k);
        }
        if self.reorder_due() {
            self.reorder_bodies();
        }
        self.build_lists();
    }

    /// The candidate lists from the spheres' and walls' positions as they are now (the
    /// rebuild's work after any renumbering; a restore calls it with the saved world's
    /// positions at its last rebuild).
    pub(super) fn build_lists(&mut self) {
        let skin = self.skin();
        let spheres_interact = self.potential.is_none();
        let s = &self.spheres;
        let pairs = if spheres_interact {
            candidate_pairs(&s.position, &s.radius, &s.body, skin)
        } else {
            Vec::new()
        };
        let (ledger, law) = (&mut self.ledger, self.params.contact.law());
        self.pairs.rebuild(pairs, &s.key, |p, ab| {
            let elastic = p.elastic_energy(&law, false, pair_r_eff(&s.radius, ab));
            ledger.contacts.close(elastic, Dissipation::default(), 0.0)
        });
        let walls = if spheres_interact {
            wall_candidates(&self.walls, s, skin)
        } else {
            Vec::new()
        };
        let closed = &mut ledger.contacts;
        (self.sphere_walls).rebuild(&walls, closed, &wall_law(law, &s.radius));
        self.index_bodies();
        // clone_from keeps the old allocation: a rebuild comes every few steps.
        self.built_sphere_pos.clone_from(&self.spheres.position);
        self.built_wall_pos = self.walls.iter().map(|w| w.position).collect();
        self.lists_stale = false;
        self.rebuilds += 1;
    }

    /// Each body's pair and wall slots, in slot order (the gather order).
    pub(super) fn index_bodies(&mut self) {
        let n_bodies = self.bodies.len();
        let body_of = |sphere: u32| self.spheres.body[sphere as usize];
        self.pairs.index_bodies(n_bodies, body_of);
        self.sphere_walls.index_bodies(n_bodies, false, body_of);
    }
}

/// The sphere–wall candidates `((wall, sphere key), sphere, wall)` of the active walls,
/// sorted by key: spheres whose support distance is within their radius and the skin.
fn wall_candidates(walls: &[Wall], s: &Spheres, skin: f64) -> Vec<((u32, u64), u32, u32)> {
    let mut cand = Vec::new();
    for (w, wall) in walls.iter().enumerate() {
        if !wall.active {
            continue;
        }
        for i in 0..s.len() {
            if wall.support_distance(&s.position[i]) < s.radius[i] + skin {
                cand.push(((w as u32, s.key[i]), i as u32, w as u32));
            }
        }
    }
    cand.sort_unstable_by_key(|c| c.0);
    cand
}
