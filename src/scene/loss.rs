//! Where grains are lost (devices.md): counted and deleted from the simulation.

use super::device::DeviceGeometry;
use nalgebra::Vector3;

/// Whether a grain of centre `p` and circumscribed radius `r_clump` has left the device:
/// past the ridge (`x > L_par + r`, or the geometry's `loss_margin`) or the rim (`r_xy > R_cyl + r`), or below the floor.
pub fn is_lost(geom: &DeviceGeometry, p: &Vector3<f64>, r_clump: f64) -> bool {
    if p.z < -r_clump {
        return true;
    }
    match *geom {
        DeviceGeometry::PlaneStrain {
            l_par, loss_margin, ..
        } => p.x > l_par + loss_margin.unwrap_or(r_clump),
        DeviceGeometry::Axisymmetric { r_cyl, .. } => p.x.hypot(p.y) > r_cyl + r_clump,
    }
}

/// Whether a grain is still in the container by the spec's rule (`x <= L_par + r`,
/// `r_xy <= R_cyl + r`, above `z = -r`): the grains whose kinetic energy the stopping rule
/// watches. With a wider `loss_margin` (YADE's scene) the grains between the two lines are
/// leaving and are not watched, as YADE's script does not watch them.
pub fn is_in_container(geom: &DeviceGeometry, p: &Vector3<f64>, r_clump: f64) -> bool {
    if p.z < -r_clump {
        return false;
    }
    match *geom {
        DeviceGeometry::PlaneStrain { l_par, .. } => p.x <= l_par + r_clump,
        DeviceGeometry::Axisymmetric { r_cyl, .. } => p.x.hypot(p.y) <= r_cyl + r_clump,
    }
}

/// One flag per body: lost or not.
pub fn lost_mask(geom: &DeviceGeometry, positions: &[Vector3<f64>], r_clump: f64) -> Vec<bool> {
    positions
        .iter()
        .map(|p| is_lost(geom, p, r_clump))
        .collect()
}
