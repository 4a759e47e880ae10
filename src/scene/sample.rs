//! A settled sample: the state every run of one generation key starts from.

use crate::dem::World;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Serialize;

/// One grain of a sample, as exact f64 values.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleBody {
    pub template: u32,
    pub position: Vector3<f64>,
    /// Quaternion `(w, i, j, k)` from the template's principal frame to the world.
    pub orientation: [f64; 4],
    pub velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
}

/// How the generation ended, as it was logged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettleReport {
    /// Steps and simulated time of the generation.
    pub steps: u64,
    pub sim_time_s: f64,
    /// Kinetic energy over its peak at the stop.
    pub ke_ratio: f64,
    /// Unbalanced-force ratio at the stop.
    pub unbalanced: f64,
    /// Grains placed in the cloud; the sample keeps those inside the real container.
    pub generated: usize,
    /// The largest overlap of the generation, as a fraction of the smaller radius.
    pub peak_overlap: f64,
    /// The energy-balance error at the stop, as a fraction of its scale.
    pub energy_error: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub bodies: Vec<SampleBody>,
    pub settle: SettleReport,
}

impl Sample {
    /// The bodies of `world` marked in `keep`.
    pub fn from_world(world: &World, keep: &[bool], settle: SettleReport) -> Self {
        let b = world.bodies();
        let bodies = (0..b.len())
            .filter(|&k| keep[k])
            .map(|k| {
                let q = b.orientation[k].quaternion();
                SampleBody {
                    template: b.template[k],
                    position: b.position[k],
                    orientation: [q.w, q.i, q.j, q.k],
                    velocity: b.velocity[k],
                    angular_velocity: b.angular_velocity[k],
                }
            })
            .collect();
        Self { bodies, settle }
    }

    /// Adds the sample's grains to `world` in their order (uids 0, 1, ...).
    pub fn add_to(&self, world: &mut World, rho: f64) {
        for s in &self.bodies {
            let [w, i, j, k] = s.orientation;
            // The stored quaternion is already unit; `new_unchecked` keeps its exact bits.
            let q = UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k));
            world.add_body(
                s.template as usize,
                rho,
                s.position,
                q,
                s.velocity,
                s.angular_velocity,
            );
        }
    }
}
