//! The JGS (experimental) angle-of-repose method (docs/physics.md#jgs-method).

use super::error::MeasureError;
use super::snapshot::{Device, Snapshot};
use nalgebra::Point3;
use std::f64::consts::PI;

/// The top of the highest grain: the highest surface point over all member spheres.
pub fn highest_point(snapshot: &Snapshot) -> Option<Point3<f64>> {
    snapshot
        .bodies
        .iter()
        .flat_map(|b| &b.spheres)
        .map(|s| Point3::new(s.center.x, s.center.y, s.center.z + s.radius))
        .max_by(|p, q| p.z.total_cmp(&q.z))
}

/// The JGS angle, degrees: from the ridge's top edge to the top of the highest grain (plane
/// strain), or the mean over `directions` rim points, one per azimuth step, of the angle
/// from the rim's top edge to that apex (axisymmetric).
pub fn jgs_angle_deg(snapshot: &Snapshot, directions: usize) -> Result<f64, MeasureError> {
    let apex = highest_point(snapshot).ok_or(MeasureError::NoParticles)?;
    let undefined = |reason: String| MeasureError::Geometry {
        method: "JGS angle",
        reason,
    };
    match &snapshot.device {
        Device::PlaneStrain {
            l_par,
            ridge_height,
            ..
        } => {
            let run = l_par - apex.x;
            if run <= 0.0 {
                return Err(undefined(format!(
                    "the highest grain's top (x = {}) is not inside the box (x < {l_par})",
                    apex.x
                )));
            }
            Ok((apex.z - ridge_height).atan2(run).to_degrees())
        }
        Device::Axisymmetric {
            r_cyl, rim_height, ..
        } => {
            if directions == 0 {
                return Err(undefined("no directions asked for".into()));
            }
            let mut sum = 0.0;
            for k in 0..directions {
                let phi = 2.0 * PI * k as f64 / directions as f64;
                let run = (apex.x - r_cyl * phi.cos()).hypot(apex.y - r_cyl * phi.sin());
                if run == 0.0 {
                    return Err(undefined("the apex lies on the rim".into()));
                }
                sum += (apex.z - rim_height).atan2(run);
            }
            Ok((sum / directions as f64).to_degrees())
        }
    }
}
