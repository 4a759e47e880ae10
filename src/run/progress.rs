//! What a run shows and keeps while it goes: a progress bar per phase on stderr (hidden
//! when stderr is not a terminal), VTK frames at intervals of simulated time, the progress
//! record, and the checkpoints when they are due.

use super::RunResult;
use super::checkpoint::{Keeper, RunState, Stage};
use super::record::{ProgressRecord, RecordState, Recorder};
use super::vtk;
use crate::dem::World;
use crate::measure::Measurements;
use crate::scene::{Flow, Observer, Phase, PhaseState, Progress};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// The observer of a run: optional bar, VTK frames, record and checkpoints.
pub struct RunObserver {
    bar: Option<(Phase, ProgressBar, Instant)>,
    show_bar: bool,
    vtk: Option<VtkFrames>,
    pub keeper: Option<Keeper>,
    recorder: Option<Recorder>,
    /// What a checkpoint holds besides the world and the phase's loop.
    pub context: Option<RunContext>,
    last: Option<ProgressRecord>,
}

/// The run around the phase, as a checkpoint keeps it.
pub struct RunContext {
    /// The result so far; its timer of the running phase is `prior_s` plus the clock.
    pub result: RunResult,
    pub prior_s: f64,
    pub clock: Instant,
    /// The settled sample's measurements (collapse only).
    pub initial: Option<Measurements>,
    /// Kernel stage times of the collapse's earlier attempts, s.
    pub stage_s: Vec<(String, f64)>,
}

struct VtkFrames {
    dir: PathBuf,
    interval_s: f64,
    next_s: f64,
    frame: usize,
    phase: Option<Phase>,
    error: Option<String>,
}

impl RunObserver {
    pub fn new(
        show_bar: bool,
        vtk: Option<(PathBuf, f64)>,
        keeper: Option<Keeper>,
        recorder: Option<Recorder>,
    ) -> Self {
        Self {
            bar: None,
            show_bar,
            keeper,
            recorder,
            context: None,
            last: None,
            vtk: vtk.map(|(dir, interval_s)| VtkFrames {
                dir,
                interval_s,
                next_s: 0.0,
                frame: 0,
                phase: None,
                error: None,
            }),
        }
    }

    /// Closes the bar and writes the last frame; returns a VTK write error, if any.
    pub fn finish(&mut self, world: &mut World) -> Option<String> {
        if let Some((_, bar, _)) = self.bar.take() {
            bar.finish();
        }
        let v = self.vtk.as_mut()?;
        if let Err(e) = vtk::write_frame(&v.dir, v.frame, world) {
            v.error.get_or_insert(e.to_string());
        }
        v.frame += 1;
        v.error.clone()
    }

    /// VTK frames written so far.
    pub fn frames(&self) -> usize {
        self.vtk.as_ref().map_or(0, |v| v.frame)
    }

    /// The VTK counter as a checkpoint keeps it: frames so far, time of the next.
    fn vtk_state(&self) -> Option<(usize, f64)> {
        self.vtk.as_ref().map(|v| (v.frame, v.next_s))
    }

    /// Goes on with the VTK counter of a checkpoint, in `phase`.
    pub fn resume_vtk(&mut self, saved: Option<(usize, f64)>, phase: Phase) {
        if let (Some(v), Some((frame, next_s))) = (self.vtk.as_mut(), saved) {
            (v.frame, v.next_s, v.phase) = (frame, next_s, Some(phase));
        }
    }

    /// Steps of the run at this point of `phase`'s world.
    fn run_steps(&self, phase: Phase, world_steps: u64) -> u64 {
        match (phase, &self.context) {
            (Phase::Collapse, Some(c)) => c.result.steps_generation + world_steps,
            _ => world_steps,
        }
    }

    fn record(&mut self, p: &Progress, world_steps: u64) {
        if self.recorder.is_none() {
            return;
        }
        let written = self.keeper.as_ref().and_then(|k| k.written.last);
        let record = ProgressRecord {
            state: RecordState::Running,
            phase: p.phase.name().into(),
            run_steps: self.run_steps(p.phase, world_steps),
            sim_time_s: p.sim_time_s,
            expected_end_s: p.earliest_end_s,
            grains: p.grains,
            lost: p.lost,
            checkpoint_at: written.map(|w| w.0),
            checkpoint_steps: written.map(|w| w.1),
            resumed_from_steps: self
                .context
                .as_ref()
                .map(|c| c.result.resumed_from_steps.clone())
                .unwrap_or_default(),
            updated_at: crate::store::now(),
        };
        if let Some(rec) = self.recorder.as_mut() {
            rec.put(record.clone(), false);
        }
        self.last = Some(record);
    }

    /// The last record, updated with the last checkpoint and marked interrupted.
    fn record_interrupted(&mut self) {
        let (Some(rec), Some(last)) = (self.recorder.as_mut(), self.last.clone()) else {
            return;
        };
        let written = self.keeper.as_ref().and_then(|k| k.written.last);
        rec.put(
            ProgressRecord {
                state: RecordState::Interrupted,
                checkpoint_at: written.map(|w| w.0),
                checkpoint_steps: written.map(|w| w.1),
                updated_at: crate::store::now(),
                ..last
            },
            true,
        );
    }

    fn update_bar(&mut self, p: &Progress) {
        if !self.show_bar {
            return;
        }
        if self.bar.as_ref().is_none_or(|(ph, _, _)| *ph != p.phase) {
            if let Some((_, old, _)) = self.bar.take() {
                old.finish();
            }
            let bar = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{prefix:>10} [{bar:30}] {msg} | ETA {eta}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.set_prefix(p.phase.name());
            self.bar = Some((p.phase, bar, Instant::now()));
        }
        let (_, bar, started) = self.bar.as_ref().expect("just set");
        // Length and position in simulated milliseconds; the end is the earliest the phase
        // can stop (it grows when the phase goes on).
        let t_ms = (p.sim_time_s * 1e3) as u64;
        let end_ms = p.earliest_end_s.map_or(t_ms + 1, |e| (e * 1e3) as u64);
        bar.set_length(end_ms.max(t_ms).max(1));
        bar.set_position(t_ms);
        let rate = p.steps as f64 / started.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!(
            "t {:.3} s | {} grains ({} lost) | KE {:.2e} J | {:.0} steps/s",
            p.sim_time_s, p.grains, p.lost, p.kinetic, rate
        ));
    }
}

impl Observer for RunObserver {
    fn at_check(&mut self, world: &World, state: PhaseState<'_>) -> Flow {
        let Some(keeper) = self.keeper.as_ref() else {
            return Flow::Go;
        };
        if !keeper.due() {
            return Flow::Go;
        }
        let Some(ctx) = self.context.as_ref() else {
            return Flow::Go;
        };
        let mut result = ctx.result.clone();
        let elapsed = ctx.prior_s + ctx.clock.elapsed().as_secs_f64();
        let (stage, point, phase) = match state {
            PhaseState::Generation { peak } => {
                result.wall_s_generation = elapsed;
                (Stage::Generation { peak }, "generation", Phase::Generation)
            }
            PhaseState::Collapse(s) => {
                result.wall_s_collapse = elapsed;
                let mut stage_s = ctx.stage_s.clone();
                super::add_stage_times(&mut stage_s, world);
                let stage = Stage::Collapse {
                    state: Box::new(s.clone()),
                    initial: Box::new(ctx.initial.clone().expect("the collapse's context")),
                    stage_s,
                };
                let point = if s.in_repose() { "repose" } else { "wall" };
                (stage, point, Phase::Collapse)
            }
        };
        let bytes = match world.save_state() {
            Ok(b) => b,
            Err(e) => {
                tracing::warn!("no checkpoint at step {}: {e}", world.step_count());
                return Flow::Go;
            }
        };
        let run_steps = self.run_steps(phase, world.step_count());
        let vtk = self.vtk_state();
        let keeper = self.keeper.as_mut().expect("checked");
        keeper.write(point, run_steps, &RunState { result, stage, vtk }, &bytes);
        if keeper.stopping() {
            self.record_interrupted();
            Flow::Stop
        } else {
            Flow::Go
        }
    }

    fn observe(&mut self, world: &mut World, p: &Progress) {
        self.update_bar(p);
        self.record(p, world.step_count());
        let Some(v) = self.vtk.as_mut() else { return };
        if v.phase != Some(p.phase) {
            // Each phase's world starts its own clock.
            v.phase = Some(p.phase);
            v.next_s = p.sim_time_s;
        }
        if p.sim_time_s + 1e-12 >= v.next_s {
            if let Err(e) = vtk::write_frame(&v.dir, v.frame, world) {
                v.error.get_or_insert(e.to_string());
            }
            v.frame += 1;
            v.next_s = p.sim_time_s + v.interval_s;
        }
    }
}
