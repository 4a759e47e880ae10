//! The sub-volume void-ratio method (docs/physics.md#void-ratio): a sub-volume homothetic to
//! the sample and centred in it, whole particles counted exactly and the cut ones by Monte
//! Carlo.

use super::error::MeasureError;
use super::particles::{Aabb, bodies_aabb, body_aabb, body_contains};
use super::settings::StateKind;
use super::snapshot::{Body, Device};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The shape of the sub-volume, which follows the sample's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SubVolumeShape {
    /// Initial states (box-shaped samples).
    Box,
    /// Final plane-strain heap: the prism of the sub-box below the plane through its bottom
    /// edge on the open side (`x = x_max`, the ridge side) and its top edge on the back side.
    HalfParallelepiped,
    /// Final axisymmetric heap: apex on the axis at the sub-box top, base at its bottom.
    Cone,
}

impl SubVolumeShape {
    pub fn for_state(device: &Device, kind: StateKind) -> Self {
        match (kind, device) {
            (StateKind::Initial, _) => Self::Box,
            (StateKind::Final, Device::PlaneStrain { .. }) => Self::HalfParallelepiped,
            (StateKind::Final, Device::Axisymmetric { .. }) => Self::Cone,
        }
    }
}

/// A sub-volume in world coordinates, built from the sample's bounding box and `C`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubVolume {
    pub shape: SubVolumeShape,
    /// The sub-box `[(1-C), C]` of the sample's box along each axis.
    pub sub_box: Aabb,
    /// Cone only: axis position and base radius `(2C-1)(X_max-X_min+Y_max-Y_min)/4`.
    pub axis: (f64, f64),
    pub cone_radius: f64,
}

impl SubVolume {
    pub fn new(shape: SubVolumeShape, sample: &Aabb, c: f64) -> Result<Self, MeasureError> {
        if !(c > 0.5 && c <= 1.0) {
            return Err(MeasureError::BadSubVolumeFactor(c));
        }
        let ext = sample.extent();
        let sub_box = Aabb {
            min: sample.min + ext * (1.0 - c),
            max: sample.min + ext * c,
        };
        Ok(Self {
            shape,
            sub_box,
            axis: (
                0.5 * (sample.min.x + sample.max.x),
                0.5 * (sample.min.y + sample.max.y),
            ),
            cone_radius: (2.0 * c - 1.0) * (ext.x + ext.y) / 4.0,
        })
    }

    /// The exact volume of the sub-volume.
    pub fn volume(&self) -> f64 {
        let b = self.sub_box.volume();
        match self.shape {
            SubVolumeShape::Box => b,
            SubVolumeShape::HalfParallelepiped => 0.5 * b,
            SubVolumeShape::Cone => PI * self.cone_radius.powi(2) * self.sub_box.extent().z / 3.0,
        }
    }

    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let (lo, hi) = (&self.sub_box.min, &self.sub_box.max);
        let in_z = (lo.z..=hi.z).contains(&p.z);
        match self.shape {
            SubVolumeShape::Box => {
                in_z && (lo.x..=hi.x).contains(&p.x) && (lo.y..=hi.y).contains(&p.y)
            }
            SubVolumeShape::HalfParallelepiped => {
                let in_box = in_z && (lo.x..=hi.x).contains(&p.x) && (lo.y..=hi.y).contains(&p.y);
                // Height of the diagonal plane: z_min at the open side x_max, z_max at x_min.
                let plane = lo.z + (hi.z - lo.z) * (hi.x - p.x) / (hi.x - lo.x);
                in_box && p.z <= plane
            }
            SubVolumeShape::Cone => {
                let r = (p.x - self.axis.0).hypot(p.y - self.axis.1);
                in_z && r <= self.cone_radius * (hi.z - p.z) / (hi.z - lo.z)
            }
        }
    }
}

/// Result of the sub-volume method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubVolumeResult {
    pub void_ratio: f64,
    /// Standard error of the void ratio from the Monte Carlo sampling (binomial per particle).
    pub void_ratio_mc_std: f64,
    pub sub_volume: f64,
    pub solid_volume: f64,
    /// Particles inside whole (all 8 bounding-box corners inside).
    pub whole_particles: usize,
    /// Particles cut by the boundary, sampled by Monte Carlo.
    pub sampled_particles: usize,
}

/// Solid volume of one grain inside the sub-volume, with its Monte Carlo variance, and
/// whether it was inside whole (`Some(true)`), sampled (`Some(false)`) or away (`None`).
fn solid_inside(
    body: &Body,
    sub: &SubVolume,
    n_mc: usize,
    rng: impl FnOnce() -> ChaCha8Rng,
) -> (f64, f64, Option<bool>) {
    let bb = body_aabb(body);
    let inside = bb.corners().iter().filter(|c| sub.contains(c)).count();
    if inside == 8 {
        // The sub-volumes are convex: a box with its corners inside is inside.
        return (body.volume, 0.0, Some(true));
    }
    // Also sample a grain with no corner inside whose box still meets the sub-volume's box
    // (possible at the cone's apex or the prism's sharp edge): dropping it would bias e up.
    if inside == 0 && !bb.intersects(&sub.sub_box) {
        return (0.0, 0.0, None);
    }
    let mut rng = rng();
    let ext = bb.extent();
    let hits = (0..n_mc)
        .filter(|_| {
            let u = Vector3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            );
            let p = bb.min + ext.component_mul(&u);
            sub.contains(&p) && body_contains(body, &p)
        })
        .count();
    let frac = hits as f64 / n_mc as f64;
    let v = bb.volume();
    (
        v * frac,
        v * v * frac * (1.0 - frac) / n_mc as f64,
        Some(false),
    )
}

/// The sub-volume void ratio `e = (V_sub - V_part) / V_part`. Grain `i` draws its points
/// from ChaCha8 stream `i` of `seed`, so the result does not depend on the thread count.
pub fn subvolume_void_ratio(
    bodies: &[Body],
    shape: SubVolumeShape,
    c: f64,
    n_mc: usize,
    seed: u64,
) -> Result<SubVolumeResult, MeasureError> {
    if bodies.is_empty() {
        return Err(MeasureError::NoParticles);
    }
    if n_mc == 0 {
        return Err(MeasureError::Geometry {
            method: "sub-volume void ratio",
            reason: "N_mc must be at least 1".into(),
        });
    }
    let sub = SubVolume::new(shape, &bodies_aabb(bodies), c)?;
    let per_body: Vec<(f64, f64, Option<bool>)> = bodies
        .par_iter()
        .enumerate()
        .map(|(i, body)| {
            solid_inside(body, &sub, n_mc, || {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(i as u64);
                rng
            })
        })
        .collect();
    // Summed in body order: the same bits for any thread count.
    let solid: f64 = per_body.iter().map(|r| r.0).sum();
    let var: f64 = per_body.iter().map(|r| r.1).sum();
    if solid <= 0.0 {
        return Err(MeasureError::Geometry {
            method: "sub-volume void ratio",
            reason: format!("no solid found in the sub-volume (C = {c})"),
        });
    }
    let v_sub = sub.volume();
    Ok(SubVolumeResult {
        void_ratio: (v_sub - solid) / solid,
        void_ratio_mc_std: v_sub / (solid * solid) * var.sqrt(),
        sub_volume: v_sub,
        solid_volume: solid,
        whole_particles: per_body.iter().filter(|r| r.2 == Some(true)).count(),
        sampled_particles: per_body.iter().filter(|r| r.2 == Some(false)).count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_sample() -> Aabb {
        Aabb {
            min: Point3::origin(),
            max: Point3::new(1.0, 1.0, 1.0),
        }
    }

    #[test]
    fn sub_box_spans_the_study_fractions() {
        let s = SubVolume::new(SubVolumeShape::Box, &unit_sample(), 0.8).unwrap();
        assert!((s.sub_box.min.x - 0.2).abs() < 1e-15 && (s.sub_box.max.z - 0.8).abs() < 1e-15);
        assert!((s.volume() - 0.6f64.powi(3)).abs() < 1e-15);
        assert!(SubVolume::new(SubVolumeShape::Box, &unit_sample(), 0.5).is_err());
        assert!(SubVolume::new(SubVolumeShape::Box, &unit_sample(), 1.01).is_err());
    }

    #[test]
    fn prism_is_below_the_diagonal_towards_the_back() {
        let s = SubVolume::new(SubVolumeShape::HalfParallelepiped, &unit_sample(), 1.0).unwrap();
        assert!((s.volume() - 0.5).abs() < 1e-15);
        // Back side (x = 0) is full height; the open side (x = 1) only its bottom edge.
        assert!(s.contains(&Point3::new(0.01, 0.5, 0.98)));
        assert!(!s.contains(&Point3::new(0.99, 0.5, 0.02)));
        assert!(s.contains(&Point3::new(0.7, 0.5, 0.29)));
        assert!(!s.contains(&Point3::new(0.7, 0.5, 0.31)));
    }

    #[test]
    fn cone_has_its_apex_at_the_top() {
        let s = SubVolume::new(SubVolumeShape::Cone, &unit_sample(), 0.8).unwrap();
        // r_c = 0.6 (1 + 1)/4 = 0.3, height 0.6.
        assert!((s.cone_radius - 0.3).abs() < 1e-15);
        assert!((s.volume() - PI * 0.09 * 0.6 / 3.0).abs() < 1e-15);
        assert!(s.contains(&Point3::new(0.5 + 0.29, 0.5, 0.21)));
        assert!(!s.contains(&Point3::new(0.5 + 0.16, 0.5, 0.5)));
        assert!(s.contains(&Point3::new(0.5, 0.5, 0.79)));
    }
}
