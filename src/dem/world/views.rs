//! The world's contacts as seen from outside the kernel, and what is measured of them.

use super::{ContactView, Partner, World, pair_r_eff, wall_law};

impl World {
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
        let (law, springs) = (self.params.contact.law(), self.params.contact.stiffness());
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
                normal_force: state.normal_force(&law, false, pair_r_eff(&s.radius, (a, b))),
            })
        });
        let member = |i: u32| (s.body[i as usize] as usize, s.member[i as usize]);
        let walls = (self.sphere_walls).wall_views(wall_law(law, &s.radius), member);
        pairs
            .chain(walls)
            .chain(self.potential.iter().flat_map(move |pm| pm.views(springs)))
    }

    /// Number of candidate pairs in the broad-phase list (for the benchmark's statistics).
    pub fn candidate_pair_count(&self) -> usize {
        self.pairs.len() + self.potential.as_ref().map_or(0, |pp| pp.candidate_count())
    }
}
