//! How much simulated time each phase of a job will take, before it runs
//! (docs/physics.md#run-phases): the deposition from the cloud, the moving wall's travel at
//! its speed, and the repose until the heap is at rest.

use crate::run::Job;
use crate::scene::{DeviceKind, Release, generation_height};
use serde::Serialize;

const G: f64 = 9.81;

/// A deposition lasts this many times the free fall from the cloud's top: fitted to stored
/// runs (plane strain, 2,150 grains: 0.72 s for a 0.34 s fall; 200 grains 0.60 s for 0.22 s;
/// axisymmetric, 2,468 grains: 0.63 s for 0.26 s; 200 grains 0.50 s for 0.16 s).
const GENERATION_PER_FALL: f64 = 2.4;

/// Repose after the wall has finished, per metre of the container's size (plane strain:
/// `l_par`; axisymmetric: `r_cyl`), s/m: the heap's flow lasts in proportion to its run-out.
/// Fitted to stored runs: plane strain 2.55 s at `l_par` 0.10 m, 1.32 s at 0.052 m, 1.20 s
/// at 0.045 m; axisymmetric 0.9 s at `r_cyl` 0.08 m.
fn repose_s(geom: &crate::scene::DeviceGeometry) -> f64 {
    match *geom {
        crate::scene::DeviceGeometry::PlaneStrain { l_par, .. } => 25.5 * l_par,
        crate::scene::DeviceGeometry::Axisymmetric { r_cyl, .. } => 11.25 * r_cyl,
    }
}

/// The void ratio of a settled sample up to its top surface (the mean surface height), which
/// sets how far the plane-strain plate rises before it clears every grain.
const SAMPLE_VOID_RATIO_TO_TOP: f64 = 0.75;

/// The plane-strain plate clears the grains this far up the sample's top (plus a grain),
/// since they flow out under it while it rises: 0.090 m of 0.135 m at V/V_ref 1, rho 1111.
const PLATE_TRAVEL_FRACTION: f64 = 0.67;

/// A heap that flowed while the plate rose slowly rests sooner after it: the repose shrinks
/// by this fraction of the rise's share of it (1.81 s after a 2.08 s rise at V/V_ref 1,
/// against 2.55 s after an instant one).
const REPOSE_SHORTENING: f64 = 0.35;

/// Simulated seconds of each phase of one job.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PhaseTimes {
    pub generation_s: f64,
    pub wall_travel_s: f64,
    pub repose_s: f64,
}

impl PhaseTimes {
    /// The model's times for a filled job.
    pub fn model(job: &Job) -> Self {
        let geom = job.device_geometry();
        let mix = job.mix();
        let r = mix.largest_circumscribed_radius();
        let n = job.n_part();
        let height = generation_height(&geom, &mix, n);
        let s = &job.stop;
        let g_eff = if s.generation_damping_in_flight {
            (1.0 - s.generation_damping) * G
        } else {
            G
        };
        let fall = (2.0 * height / g_eff).sqrt();
        let generation_s =
            (GENERATION_PER_FALL * fall).clamp(s.generation_min_time_s, s.generation_max_time_s);
        let sample_top =
            n as f64 * mix.mean_volume() * (1.0 + SAMPLE_VOID_RATIO_TO_TOP) / geom.base_area();
        let travel = match job.device {
            DeviceKind::PlaneStrain => {
                PLATE_TRAVEL_FRACTION * (sample_top.min(geom.container_height()) + 2.0 * r)
            }
            DeviceKind::Axisymmetric => geom.max_wall_travel(),
        }
        .min(geom.max_wall_travel());
        let wall_travel_s = match job.release() {
            Release::Speed(v) => travel / v,
            Release::Instant => 0.0,
        };
        let mut repose = repose_s(&geom);
        if job.device == DeviceKind::PlaneStrain {
            repose *= 1.0 - REPOSE_SHORTENING * (wall_travel_s / repose).min(1.0);
        }
        let repose_s = repose.clamp(s.repose_min_time_s, s.repose_max_time_s);
        Self {
            generation_s,
            wall_travel_s,
            repose_s,
        }
    }

    /// Simulated time after the generation.
    pub fn collapse_s(&self) -> f64 {
        self.wall_travel_s + self.repose_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(text: &str) -> Job {
        Job::from_json(text).unwrap().filled().unwrap().0
    }

    #[test]
    fn wall_travel_follows_the_wall_speed() {
        // The axisymmetric cylinder slides 8 cm at the study's 0.67 mm/s: 120 s at V/V_ref 1,
        // a tenth of it at 10.
        let slow = PhaseTimes::model(&job(
            r#"{"device": "axisymmetric", "wall_speed_factor": 1}"#,
        ));
        let fast = PhaseTimes::model(&job(
            r#"{"device": "axisymmetric", "wall_speed_factor": 10}"#,
        ));
        assert!((slow.wall_travel_s - 120.0).abs() < 5.0, "{slow:?}");
        assert!((slow.wall_travel_s / fast.wall_travel_s - 10.0).abs() < 1e-9);
        assert_eq!(slow.generation_s, fast.generation_s);
        let instant = PhaseTimes::model(&job(
            r#"{"device": "plane-strain", "wall_speed_factor": "instant"}"#,
        ));
        assert_eq!(instant.wall_travel_s, 0.0);
        assert!(instant.generation_s >= 0.3 && instant.repose_s >= 0.5);
    }
}
