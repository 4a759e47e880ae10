//! Where the collapse's loop stands between two checks: the moving wall's schedule, the
//! lost grains, the kinetic energy's peak and the last unbalanced force. With the world,
//! all a checkpoint needs to go on.

use super::device::DeviceGeometry;
use super::kinetic::kinetic_energy_of;
use super::loss::is_in_container;
use super::walls::{Release, WallDrive};
use crate::dem::World;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CollapseState {
    pub drive: WallDrive,
    /// The world's step count when the collapse began.
    pub start_steps: u64,
    pub lost: usize,
    /// The peak of the kinetic energy in the container, J.
    #[serde(with = "crate::codec::f64_bits")]
    pub peak: f64,
    /// The unbalanced-force ratio at the last check (infinite before the first).
    #[serde(with = "crate::codec::f64_bits")]
    pub unbalanced: f64,
}

impl CollapseState {
    /// The state before the collapse's first step.
    pub fn start(world: &World, geom: &DeviceGeometry, release: Release) -> Self {
        let radii = super::circumscribed_radii(world);
        let b = world.bodies();
        Self {
            drive: WallDrive::new(geom, release, world),
            start_steps: world.step_count(),
            lost: 0,
            peak: kinetic_energy_of(b, |k| {
                is_in_container(geom, &b.position[k], radii[b.template[k] as usize])
            }),
            unbalanced: f64::INFINITY,
        }
    }

    /// Whether the moving wall has finished its schedule (the repose has begun).
    pub fn in_repose(&self) -> bool {
        self.drive.finished_at().is_some()
    }
}
