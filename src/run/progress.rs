//! What a run shows while it goes: a progress bar per phase on stderr (hidden when stderr
//! is not a terminal) and VTK frames at intervals of simulated time.

use super::vtk;
use crate::dem::World;
use crate::scene::{Observer, Phase, Progress};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// The observer of a run: optional bar, optional VTK frames.
pub struct RunObserver {
    bar: Option<(Phase, ProgressBar, Instant)>,
    show_bar: bool,
    vtk: Option<VtkFrames>,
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
    pub fn new(show_bar: bool, vtk: Option<(PathBuf, f64)>) -> Self {
        Self {
            bar: None,
            show_bar,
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
    fn observe(&mut self, world: &mut World, p: &Progress) {
        self.update_bar(p);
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
