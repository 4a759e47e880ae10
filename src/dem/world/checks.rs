//! The step's checks: the overlap limit, the energy balance and its ledger, and the
//! reports of an unstable run that name the contact or body at fault.

use super::{World, pair_r_eff, wall_law};
use crate::dem::contact::ContactId;
use crate::dem::contact::id::Worst;
use crate::dem::energy::EnergyReport;
use crate::dem::error::Unstable;

impl World {
    /// Records the step's largest overlap; fails past the limit, naming the contact.
    pub(super) fn check_overlap(&mut self, worst: Worst) -> Result<(), Unstable> {
        self.ledger.peak_overlap = self.ledger.peak_overlap.max(worst.ratio);
        if worst.ratio <= self.params.max_overlap_fraction {
            return Ok(());
        }
        let radius = match worst.at {
            ContactId::PotentialPair(_) | ContactId::PotentialWall(_) => "rounding radius",
            ContactId::SpherePair(_) | ContactId::SphereWall(_) => "radius",
        };
        Err(self.unstable(format!(
            "overlap {:.3} of the smaller {radius} at {} (limit {})",
            worst.ratio,
            self.describe_contact(worst.at),
            self.params.max_overlap_fraction
        )))
    }

    /// The energy balance starts from the state now, unless it has started already.
    pub(super) fn open_energy_balance(&mut self) {
        if self.ledger.baseline.is_none() {
            self.ledger.baseline = Some(self.energy().total);
        }
    }

    pub(super) fn unstable(&self, reason: String) -> Unstable {
        Unstable {
            step: self.step,
            reason,
            peak_overlap: self.ledger.peak_overlap,
            energy_error: self.energy_error_fraction(),
        }
    }

    fn describe_contact(&self, id: ContactId) -> String {
        let uid = |s: u32| self.bodies.uid[self.spheres.body[s as usize] as usize];
        match (id, &self.potential) {
            (ContactId::SphereWall(k), _) => {
                let w = &self.sphere_walls.slots[k as usize];
                format!(
                    "the contact of body uid {} with wall `{}`",
                    uid(w.a),
                    self.walls[w.b as usize].name
                )
            }
            (ContactId::SpherePair(k), _) => {
                let (a, b) = self.pairs.ab[k as usize];
                format!("the contact of bodies uid {} and {}", uid(a), uid(b))
            }
            (_, Some(pm)) => pm.describe(id, &self.bodies, &self.walls),
            (_, None) => format!("{id:?}"),
        }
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

    pub(super) fn check_energy(&mut self) -> Result<(), Unstable> {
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
        let (law, radius) = (self.params.contact.law(), &self.spheres.radius);
        for (state, &k) in self.pairs.state.iter().zip(&self.pairs.owner) {
            let r_eff = pair_r_eff(radius, self.pairs.ab[k as usize]);
            r.add_springs(state.elastic_energy(&law, false, r_eff));
        }
        self.sphere_walls.add_energy(&mut r, &wall_law(law, radius));
        if let Some(pm) = &self.potential {
            pm.add_energy(&mut r, self.params.contact.stiffness());
        }
        self.ledger.complete(&mut r);
        r
    }
}
