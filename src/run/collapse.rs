//! The collapse phase: the collapse's world from the settled sample with the initial
//! measurements, then the collapse and repose, from the start or from a checkpoint.

use super::job::Job;
use super::progress::{RunContext, RunObserver};
use super::result::{RunResult, SleepReport};
use super::{RunError, RunOptions, interrupted, snapshot_of, write_snapshot};
use crate::dem::{Params, World};
use crate::measure::{Measurements, StateKind, measure_heap};
use crate::scene::{
    CollapseOutcome, CollapseState, DeviceGeometry, GrainMix, Sample, collapse, generation_height,
    run_world,
};
use std::time::Instant;

/// What the collapse's world is built from.
pub(super) struct CollapseContext {
    pub geom: DeviceGeometry,
    pub mix: GrainMix,
    pub params: Params,
    pub height: f64,
}

pub(super) fn collapse_context(job: &Job) -> CollapseContext {
    let geom = job.device_geometry();
    let mix = job.mix();
    let (dt, _) = job.time_step();
    let mut params = Params {
        dt,
        seed: job.seed,
        contact: job.contact.model(),
        local_damping: 0.0,
        sleep: job.sleep.rule(
            mix.smallest_circumscribed_radius(),
            Params::default().gravity.norm(),
            dt,
        ),
        potential_solver: job.potential_solver,
        ..Params::default()
    };
    job.stability.apply(&mut params, job.free_fall_overlap());
    let height = generation_height(&geom, &mix, job.n_part());
    CollapseContext {
        geom,
        mix,
        params,
        height,
    }
}

/// Where a collapse starts: its world, its state and the settled sample's measurements.
pub(super) struct CollapseStart {
    pub world: World,
    pub state: CollapseState,
    pub initial: Measurements,
}

/// The collapse's world from the settled sample, its one step with the walls at rest (the
/// sample's contacts exist for the initial measurement), the initial measurements and the
/// collapse's starting state; `None` when that step already failed (`r` says why).
pub(super) fn start_collapse(
    job: &Job,
    opts: &RunOptions,
    r: &mut RunResult,
    sample: &Sample,
) -> Result<Option<CollapseStart>, RunError> {
    let ctx = collapse_context(job);
    let mut world = run_world(sample, job.rho, ctx.params, &ctx.geom, ctx.height, &ctx.mix);
    if let Err(u) = world.step() {
        r.diagnostics.unstable_step = Some(u.step);
        r.diagnostics.unstable_reason = Some(u.reason);
        return Ok(None);
    }
    let initial = snapshot_of(&mut world, ctx.geom.measure_device());
    if let Some(path) = &opts.save_sample {
        write_snapshot(path, &initial, "the settled sample")?;
    }
    let started = Instant::now();
    let measured = measure_heap(&initial, &job.measure, StateKind::Initial);
    r.wall_s_measure = started.elapsed().as_secs_f64();
    let state = CollapseState::start(&world, &ctx.geom, job.release());
    Ok(Some(CollapseStart {
        world,
        state,
        initial: measured,
    }))
}

/// Adds `world`'s kernel stage times to `into` (by stage name).
pub(crate) fn add_stage_times(into: &mut Vec<(String, f64)>, world: &World) {
    for (name, s) in world.stage_times().seconds() {
        match into.iter_mut().find(|(n, _)| n == name) {
            Some((_, t)) => *t += s,
            None => into.push((name.to_string(), s)),
        }
    }
}

/// What the collapse phase produced: the world at its end and how it ended.
pub(super) struct CollapseReport {
    pub world: World,
    pub outcome: CollapseOutcome,
    /// The settled sample's measurements, passed through.
    pub initial: Measurements,
    /// Wall seconds and kernel stage times, earlier attempts included.
    pub wall_s: f64,
    pub stage_s: Vec<(String, f64)>,
    /// Why the VTK frames could not all be written.
    pub vtk_error: Option<String>,
}

/// The collapse and repose from `start`. `r`: the result so far, as the observer keeps it
/// in checkpoints; `prior`: the collapse's wall time and kernel stage times of earlier
/// attempts.
pub(super) fn collapse_phase(
    job: &Job,
    opts: &RunOptions,
    r: &RunResult,
    start: CollapseStart,
    prior: (f64, Vec<(String, f64)>),
    observer: &mut RunObserver,
) -> Result<CollapseReport, RunError> {
    let CollapseStart {
        mut world, state, ..
    } = start;
    let clock = Instant::now();
    observer.context = Some(RunContext {
        result: r.clone(),
        prior_s: prior.0,
        clock,
        initial: Some(start.initial),
        stage_s: prior.1,
    });
    let outcome = collapse(
        &mut world,
        &job.device_geometry(),
        state,
        &job.stop,
        observer,
    );
    let ctx = observer.context.take().expect("set above");
    let outcome = outcome.map_err(|i| interrupted(opts, i.step))?;
    let vtk_error = observer.finish(&mut world);
    let mut stage_s = ctx.stage_s;
    add_stage_times(&mut stage_s, &world);
    Ok(CollapseReport {
        world,
        outcome,
        initial: ctx.initial.expect("set above"),
        wall_s: ctx.prior_s + clock.elapsed().as_secs_f64(),
        stage_s,
        vtk_error,
    })
}

impl CollapseReport {
    /// Records the phase in `r`: its warnings and notes, counters and end state.
    pub fn record(&self, r: &mut RunResult) {
        if let Some(e) = &self.vtk_error {
            r.warnings.push(format!("VTK output: {e}"));
        }
        r.wall_s_collapse = self.wall_s;
        self.record_potential_stats(r);
        let (world, o) = (&self.world, &self.outcome);
        r.status = o.status;
        r.stage_s_collapse = self.stage_s.iter().cloned().collect();
        r.rebuilds_collapse = world.rebuild_count();
        r.sleep = world.params().sleep.map(|rule| {
            let s = world.sleep_stats();
            SleepReport {
                asleep_fraction: s.asleep_fraction(),
                fell_asleep: s.fell_asleep,
                woken: s.woken,
                asleep_end: s.asleep_now,
                speed_m_s: rule.speed,
                calm_steps: rule.calm_steps,
            }
        });
        r.steps_collapse = world.step_count();
        r.sim_time_s = o.sim_time_s;
        r.steps_per_s = r.steps_collapse as f64 / r.wall_s_collapse.max(1e-9);
        r.cundall_number = r.initial_particles as f64 * r.steps_per_s;
        r.lost_particles = o.lost;
        r.remaining_particles = o.remaining;
        r.heap_formed = o.wall_opened && o.lost > 0;
        let d = &mut r.diagnostics;
        d.peak_overlap_collapse = Some(world.peak_overlap_fraction());
        d.energy_error_end = Some(world.energy_error_fraction());
        d.wall_finished_at_s = o.wall_finished_at_s;
        d.wall_travel_m = Some(o.wall_travel_m);
        d.wall_removed = o.wall_removed;
        d.kinetic_end_j = Some(o.kinetic_end);
        d.kinetic_peak_j = Some(o.kinetic_peak);
        d.ke_ratio = Some(o.ke_ratio);
        d.unbalanced = o.unbalanced.is_finite().then_some(o.unbalanced);
        if let Some(u) = &o.unstable {
            d.unstable_step = Some(u.step);
            d.unstable_reason = Some(u.reason.clone());
        }
    }

    /// Never silent: every potential-particle solve that missed its tolerance is in the
    /// result.
    fn record_potential_stats(&self, r: &mut RunResult) {
        let Some(s) = self.world.potential_stats() else {
            return;
        };
        r.notes.push(format!(
            "potential-particle contact detection in the collapse: {} solves, {} failed from their start and were retried cold, {} unresolved (the previous force held for that step)",
            s.detections, s.failures, s.unresolved
        ));
        if s.unresolved > 0 {
            r.warnings.push(format!(
                "{} potential-particle contact solves did not converge",
                s.unresolved
            ));
        }
    }
}
