//! Collapse and repose (docs/physics.md#collapse-and-repose): the run's contact properties
//! and no local damping, the moving wall driven by its schedule, lost grains counted and
//! deleted, and the stopping rule: at least `repose_min_time_s` after the wall finished,
//! the kinetic energy of the grains left in the container (`loss::is_in_container`) is
//! below `repose_ke_ratio` of its peak, or the unbalanced-force ratio is below
//! `repose_unbalanced` with the kinetic energy below `repose_ke_ratio_unbalanced` of its
//! peak; `repose_max_time_s` after the wall finished the run is `not_settled`.

use super::device::DeviceGeometry;
use super::loss::{is_in_container, lost_mask};
use super::observer::{Observer, Phase, Progress, kinetic_energy_of};
use super::sample::Sample;
use super::stop::{StopRules, at_rest};
use super::walls::{Release, Stage, WallDrive, device_walls};
use crate::dem::{Params, Unstable, World};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    Settled,
    NotSettled,
    Unstable,
}

/// How the collapse ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollapseOutcome {
    pub status: RunStatus,
    /// Steps of the collapse and repose.
    pub steps: u64,
    pub sim_time_s: f64,
    pub lost: usize,
    pub remaining: usize,
    /// When the moving wall finished its schedule (simulated time of the collapse), s.
    pub wall_finished_at_s: Option<f64>,
    /// Distance the moving wall travelled, m.
    pub wall_travel_m: f64,
    /// Whether the wall opened the container at all (`geometry.wall_travel` = 0 keeps it shut).
    pub wall_opened: bool,
    /// The plate was lifted clear and removed (plane strain).
    pub wall_removed: bool,
    /// Kinetic energy at the end, J, and over its peak of the collapse.
    pub kinetic_end: f64,
    pub kinetic_peak: f64,
    pub ke_ratio: f64,
    /// Unbalanced-force ratio at the last check.
    pub unbalanced: f64,
    /// The kernel's report when it stopped the run.
    pub unstable: Option<Unstable>,
}

/// The run's world: the sample in the real container, with `params` (the run's contact
/// model, no local damping). Every contact starts fresh, a hit and a fresh generation alike.
pub fn run_world(
    sample: &Sample,
    rho: f64,
    params: Params,
    geom: &DeviceGeometry,
    wall_height: f64,
    model: super::GrainModel,
) -> World {
    let mut world = model.world(params);
    for wall in device_walls(geom, wall_height, Stage::Run) {
        world.add_wall(wall);
    }
    sample.add_to(&mut world, rho);
    world
}

/// Runs the collapse and repose on `world` (built by [`run_world`]).
pub fn collapse(
    world: &mut World,
    geom: &DeviceGeometry,
    release: Release,
    stop: &StopRules,
    observer: &mut dyn Observer,
) -> CollapseOutcome {
    let r_clump = super::circumscribed_radius(&world.templates()[0]);
    let mut drive = WallDrive::new(geom, release, world);
    // The stopping rule watches the grains still in the container.
    let kinetic_energy = |b: &crate::dem::Bodies| {
        kinetic_energy_of(b, |k| is_in_container(geom, &b.position[k], r_clump))
    };
    let start_steps = world.step_count();
    let mut lost = 0usize;
    let mut peak = kinetic_energy(world.bodies());
    let mut unbalanced = f64::INFINITY;
    let mut unstable = None;
    let start = Progress {
        phase: Phase::Collapse,
        sim_time_s: world.time(),
        steps: 0,
        grains: world.bodies().len(),
        lost: 0,
        kinetic: peak,
        earliest_end_s: None,
        latest_end_s: f64::INFINITY,
    };
    observer.observe(world, &start);
    let status = 'run: loop {
        for _ in 0..stop.check_interval_steps {
            drive.before_step(world);
            if let Err(e) = world.step() {
                unstable = Some(e);
                break 'run RunStatus::Unstable;
            }
            if let Some(mask) = lost_mask(geom, &world.bodies().position, r_clump) {
                lost += world.remove_bodies(&mask).len();
            }
            peak = peak.max(kinetic_energy(world.bodies()));
        }
        let ke = kinetic_energy(world.bodies());
        let t = world.time();
        let finished = drive.finished_at();
        let wall_end = drive.expected_finish_s(world);
        observer.observe(
            world,
            &Progress {
                phase: Phase::Collapse,
                sim_time_s: t,
                steps: world.step_count() - start_steps,
                grains: world.bodies().len(),
                lost,
                kinetic: ke,
                earliest_end_s: wall_end.map(|f| f + stop.repose_min_time_s),
                latest_end_s: finished.map_or(f64::INFINITY, |f| f + stop.repose_max_time_s),
            },
        );
        let Some(finished) = finished else { continue };
        let since = t - finished;
        if since < stop.repose_min_time_s {
            continue;
        }
        unbalanced = world.unbalanced_force();
        if world.bodies().is_empty()
            || at_rest(
                ke,
                peak,
                unbalanced,
                stop.repose_ke_ratio,
                stop.repose_unbalanced,
                stop.repose_ke_ratio_unbalanced,
            )
        {
            tracing::info!(
                "heap at rest {since:.3} s after the wall finished: kinetic energy {:.3e} of its peak, unbalanced force {unbalanced:.3e}",
                ke / peak.max(f64::MIN_POSITIVE)
            );
            break RunStatus::Settled;
        }
        if since >= stop.repose_max_time_s {
            break RunStatus::NotSettled;
        }
    };
    let ke = kinetic_energy(world.bodies());
    CollapseOutcome {
        status,
        steps: world.step_count() - start_steps,
        sim_time_s: world.time(),
        lost,
        remaining: world.bodies().len(),
        wall_finished_at_s: drive.finished_at(),
        wall_travel_m: drive.travelled(world),
        wall_opened: drive.opened(),
        wall_removed: drive.removed(),
        kinetic_end: ke,
        kinetic_peak: peak,
        ke_ratio: if peak > 0.0 { ke / peak } else { 0.0 },
        unbalanced,
        unstable,
    }
}
