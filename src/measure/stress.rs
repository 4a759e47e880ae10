//! The global stress tensor of a heap at rest, with the gravity term (docs/physics.md#stress).

use super::delaunay::delaunay_volume;
use super::error::MeasureError;
use super::snapshot::{Other, Snapshot};
use nalgebra::{Matrix3, Point3};
use serde::{Deserialize, Serialize};

/// The stress state of a heap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StressState {
    /// `sigma_ij = (1/V) [sum_walls f_i x_j + sum_p m g_i x_j]`, tension positive, Pa (rows i).
    pub sigma: [[f64; 3]; 3],
    /// `V`: Delaunay volume of the centres (their convex hull), m^3.
    pub volume: f64,
    /// `p = tr(s) / 3` with `s = -sigma` (compression positive), Pa.
    pub mean_stress: f64,
    /// Principal values of the symmetric part of `s`, largest first, Pa.
    pub principal: [f64; 3],
    /// `atan((s1 - s3) / (2 sqrt(s1 s3)))`, degrees; `None` unless `s3 > 0`.
    pub phi_mob_deg: Option<f64>,
}

/// `sigma` of the formula, before dividing by the volume.
pub fn stress_moment(snapshot: &Snapshot) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for c in snapshot
        .contacts
        .iter()
        .filter(|c| matches!(c.b, Other::Wall(_)))
    {
        m += c.force_on_a * c.point.coords.transpose();
    }
    for b in &snapshot.bodies {
        m += (snapshot.gravity * b.mass) * b.center.coords.transpose();
    }
    m
}

/// Principal values (largest first) of a symmetric matrix.
pub fn principal_values(s: &Matrix3<f64>) -> [f64; 3] {
    let mut v: Vec<f64> = s.symmetric_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| b.total_cmp(a));
    [v[0], v[1], v[2]]
}

/// `phi_mob` from the extreme principal stresses, compression positive.
pub fn phi_mob_deg(s1: f64, s3: f64) -> Result<f64, MeasureError> {
    if s3 <= 0.0 {
        return Err(MeasureError::Undefined {
            what: "phi_mob",
            reason: format!("the minor principal stress is not compressive (s3 = {s3} Pa)"),
        });
    }
    Ok(((s1 - s3) / (2.0 * (s1 * s3).sqrt())).atan().to_degrees())
}

pub fn stress_state(snapshot: &Snapshot) -> Result<StressState, MeasureError> {
    if snapshot.bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    let centres: Vec<Point3<f64>> = snapshot.bodies.iter().map(|b| b.center).collect();
    let volume = delaunay_volume(&centres)?;
    if volume <= 0.0 {
        return Err(MeasureError::Undefined {
            what: "stress",
            reason: "the centres span no volume".into(),
        });
    }
    let sigma = stress_moment(snapshot) / volume;
    let s = -(sigma + sigma.transpose()) * 0.5;
    let principal = principal_values(&s);
    Ok(StressState {
        sigma: std::array::from_fn(|i| std::array::from_fn(|j| sigma[(i, j)])),
        volume,
        mean_stress: s.trace() / 3.0,
        principal,
        phi_mob_deg: phi_mob_deg(principal[0], principal[2]).ok(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_mob_of_a_triaxial_state() {
        // s1 = 3 s3 is sin(phi) = (s1 - s3)/(s1 + s3) = 1/2: 30 degrees.
        assert!((phi_mob_deg(3.0, 1.0).unwrap() - 30.0).abs() < 1e-12);
        assert!(phi_mob_deg(1.0, 0.0).is_err());
        assert!(phi_mob_deg(2.0, 2.0).unwrap().abs() < 1e-12);
    }

    #[test]
    fn principal_values_are_sorted() {
        let s = Matrix3::new(2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 5.0);
        let p = principal_values(&s);
        assert!(
            (p[0] - 5.0).abs() < 1e-12 && (p[1] - 3.0).abs() < 1e-12 && (p[2] - 1.0).abs() < 1e-12
        );
    }
}
