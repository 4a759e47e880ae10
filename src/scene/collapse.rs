//! Collapse and repose (docs/physics.md#collapse-and-repose): the run's contact properties
//! and no local damping, the moving wall driven by its schedule, lost grains counted and
//! deleted, and the stopping rule: at least `repose_min_time_s` after the wall finished,
//! the kinetic energy of the grains left in the container (`loss::is_in_container`) is
//! below `repose_ke_ratio` of its peak, or the unbalanced-force ratio is below
//! `repose_unbalanced` with the kinetic energy below `repose_ke_ratio_unbalanced` of its
//! peak; `repose_max_time_s` after the wall finished the run is `not_settled`.

pub use super::collapse_state::CollapseState;
use super::device::DeviceGeometry;
use super::kinetic::kinetic_energy_of;
use super::loss::{is_in_container, lost_mask};
use super::observer::{Flow, Observer, Phase, PhaseState, Progress};
use super::sample::Sample;
use super::stop::{StopRules, at_rest};
use super::walls::{Stage, device_walls};
use crate::dem::{Params, Unstable, World};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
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
    mix: &super::GrainMix,
) -> World {
    let mut world = empty_run_world(params, geom, wall_height, mix);
    sample.add_to(&mut world, rho);
    world
}

/// The run's world without grains: what a checkpoint's state is restored into.
pub fn empty_run_world(
    params: Params,
    geom: &DeviceGeometry,
    wall_height: f64,
    mix: &super::GrainMix,
) -> World {
    let mut world = mix.world(params);
    for wall in device_walls(geom, wall_height, Stage::Run) {
        world.add_wall(wall);
    }
    world
}

/// The collapse stopped by its observer ([`Flow::Stop`]) at this step of the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Interrupted {
    pub step: u64,
}

/// Runs the collapse and repose on `world` (built by [`run_world`]), from its start or from
/// a saved `state` (with the world restored to the same step).
pub fn collapse(
    world: &mut World,
    geom: &DeviceGeometry,
    state: CollapseState,
    stop: &StopRules,
    observer: &mut dyn Observer,
) -> Result<CollapseOutcome, Interrupted> {
    let radii = super::circumscribed_radii(world);
    let mut s = state;
    // The stopping rule watches the grains still in the container.
    let kinetic_energy = |b: &crate::dem::Bodies| {
        kinetic_energy_of(b, |k| {
            is_in_container(geom, &b.position[k], radii[b.template[k] as usize])
        })
    };
    let mut unstable = None;
    let progress = |world: &mut World, s: &CollapseState, ke: f64| Progress {
        phase: Phase::Collapse,
        sim_time_s: world.time(),
        steps: world.step_count() - s.start_steps,
        grains: world.bodies().len(),
        lost: s.lost,
        kinetic: ke,
        earliest_end_s: s
            .drive
            .expected_finish_s(world)
            .map(|f| f + stop.repose_min_time_s),
        latest_end_s: s
            .drive
            .finished_at()
            .map_or(f64::INFINITY, |f| f + stop.repose_max_time_s),
    };
    let ke = kinetic_energy(world.bodies());
    let p = progress(world, &s, ke);
    observer.observe(world, &p);
    let status = 'run: loop {
        for _ in 0..stop.check_interval_steps {
            s.drive.before_step(world);
            if let Err(e) = world.step() {
                unstable = Some(e);
                break 'run RunStatus::Unstable;
            }
            let b = world.bodies();
            if let Some(mask) = lost_mask(geom, &b.position, &b.template, &radii) {
                s.lost += world.remove_bodies(&mask).len();
            }
            s.peak = s.peak.max(kinetic_energy(world.bodies()));
        }
        let ke = kinetic_energy(world.bodies());
        let p = progress(world, &s, ke);
        observer.observe(world, &p);
        if let Some(status) = verdict(world, &mut s, ke, stop) {
            break status;
        }
        if observer.at_check(world, PhaseState::Collapse(&s)) == Flow::Stop {
            return Err(Interrupted {
                step: world.step_count(),
            });
        }
    };
    let ke = kinetic_energy(world.bodies());
    Ok(CollapseOutcome {
        status,
        steps: world.step_count() - s.start_steps,
        sim_time_s: world.time(),
        lost: s.lost,
        remaining: world.bodies().len(),
        wall_finished_at_s: s.drive.finished_at(),
        wall_travel_m: s.drive.travelled(world),
        wall_opened: s.drive.opened(),
        wall_removed: s.drive.removed(),
        kinetic_end: ke,
        kinetic_peak: s.peak,
        ke_ratio: if s.peak > 0.0 { ke / s.peak } else { 0.0 },
        unbalanced: s.unbalanced,
        unstable,
    })
}

/// The stopping rule at a check: `Some` when the collapse ends here.
fn verdict(world: &World, s: &mut CollapseState, ke: f64, stop: &StopRules) -> Option<RunStatus> {
    let finished = s.drive.finished_at()?;
    let since = world.time() - finished;
    if since < stop.repose_min_time_s {
        return None;
    }
    s.unbalanced = world.unbalanced_force();
    if world.bodies().is_empty()
        || at_rest(
            ke,
            s.peak,
            s.unbalanced,
            stop.repose_ke_ratio,
            stop.repose_unbalanced,
            stop.repose_ke_ratio_unbalanced,
        )
    {
        tracing::info!(
            "heap at rest {since:.3} s after the wall finished: kinetic energy {:.3e} of its peak, unbalanced force {:.3e}",
            ke / s.peak.max(f64::MIN_POSITIVE),
            s.unbalanced
        );
        return Some(RunStatus::Settled);
    }
    (since >= stop.repose_max_time_s).then_some(RunStatus::NotSettled)
}
