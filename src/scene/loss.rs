//! Where grains are lost (docs/physics.md#lost-grains): counted and deleted from the simulation.

use super::device::DeviceGeometry;
use nalgebra::Vector3;

/// Whether a grain of centre `p` and circumscribed radius `r_clump` has left the device:
/// past the ridge (`x > L_par + r`, or the geometry's `loss_margin`) or the rim
/// (`r_xy > R_cyl + r`), or below the floor.
pub fn is_lost(geom: &DeviceGeometry, p: &Vector3<f64>, r_clump: f64) -> bool {
    let margin = match *geom {
        DeviceGeometry::PlaneStrain { loss_margin, .. } => loss_margin.unwrap_or(r_clump),
        DeviceGeometry::Axisymmetric { .. } => r_clump,
    };
    beyond(geom, p, margin, r_clump)
}

/// Whether a grain is still in the container by the study's rule (`x <= L_par + r`,
/// `r_xy <= R_cyl + r`, above `z = -r`): the grains whose kinetic energy the stopping rule
/// watches. With a wider `loss_margin` (YADE's scene) the grains between the two lines are
/// leaving and are not watched, as YADE's script does not watch them.
pub fn is_in_container(geom: &DeviceGeometry, p: &Vector3<f64>, r_clump: f64) -> bool {
    !beyond(geom, p, r_clump, r_clump)
}

/// Past the ridge or the rim by more than `margin`, or below the floor by more than `r_clump`.
fn beyond(geom: &DeviceGeometry, p: &Vector3<f64>, margin: f64, r_clump: f64) -> bool {
    p.z < -r_clump
        || match *geom {
            DeviceGeometry::PlaneStrain { l_par, .. } => p.x > l_par + margin,
            DeviceGeometry::Axisymmetric { r_cyl, .. } => p.x.hypot(p.y) > r_cyl + margin,
        }
}

/// One flag per body, lost or not (body `k` of template `templates[k]`, whose
/// circumscribed radius is `radii[templates[k]]`); `None` (and no allocation) when none
/// is, as in most steps.
pub fn lost_mask(
    geom: &DeviceGeometry,
    positions: &[Vector3<f64>],
    templates: &[u32],
    radii: &[f64],
) -> Option<Vec<bool>> {
    let lost = |k: usize| is_lost(geom, &positions[k], radii[templates[k] as usize]);
    (0..positions.len())
        .any(lost)
        .then(|| (0..positions.len()).map(lost).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each grain is lost by its own class's radius: past the ridge by 1.5 small radii, a
    /// small grain is lost and a large one (twice the radius) is not.
    #[test]
    fn each_grain_is_lost_by_its_own_radius() {
        let geom = DeviceGeometry::resolve(
            super::super::DeviceKind::PlaneStrain,
            2150,
            &Default::default(),
        );
        let DeviceGeometry::PlaneStrain { l_par, .. } = geom else {
            unreachable!()
        };
        let radii = [0.005, 0.0025];
        let p = Vector3::new(l_par + 1.5 * 0.0025, 0.05, 0.01);
        let mask = lost_mask(&geom, &[p, p], &[0, 1], &radii).unwrap();
        assert_eq!(mask, vec![false, true]);
        assert!(lost_mask(&geom, &[p], &[0], &radii).is_none());
    }
}
