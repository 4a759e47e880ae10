//! The measurement phase: the heap, at rest only, with the initial sample's measurements,
//! and the figures derived from them.

use super::job::{Job, Model};
use super::result::RunResult;
use super::{RunError, RunOptions, snapshot_of, write_snapshot};
use crate::dem::World;
use crate::measure::{Measurements, StateKind, measure_heap};
use crate::scene::{CollapseOutcome, DeviceGeometry, RunStatus};
use std::time::Instant;

/// What the measurement phase produced.
pub(super) struct MeasurementReport {
    /// The heap's measurements merged with the initial ones (the initial ones alone when
    /// the heap was not measured).
    pub measurements: Measurements,
    /// Why something was not measured, or may mean little.
    pub notes: Vec<String>,
    pub wall_s: f64,
}

/// The heap at the collapse's end, measured when the run settled, and the end state
/// saved when asked.
pub(super) fn measurement_phase(
    job: &Job,
    opts: &RunOptions,
    status: RunStatus,
    world: &mut World,
    initial: Measurements,
    outcome: &CollapseOutcome,
) -> Result<MeasurementReport, RunError> {
    let started = Instant::now();
    let end = snapshot_of(world, job.device_geometry().measure_device());
    let mut notes = Vec::new();
    let mut measurements = if status == RunStatus::Settled {
        measure_heap(&end, &job.measure, StateKind::Final).merged(initial)
    } else {
        notes.push(format!(
            "the run ended {}: the heap was not measured",
            match status {
                RunStatus::NotSettled => "not settled",
                _ => "unstable",
            }
        ));
        initial
    };
    if !outcome.wall_opened {
        without_heap_quantities(&mut measurements);
        notes.push(
            "the moving wall never opened (geometry.wall_travel = 0): the sample stayed in its closed container and no heap formed, so no angle of repose (nor heap-shaped void ratio) was measured"
                .into(),
        );
    } else if outcome.lost == 0 {
        notes.push("no grain left the container: the heap may not have formed".into());
    }
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(path) = &opts.save_state {
        write_snapshot(path, &end, "the end state")?;
    }
    Ok(MeasurementReport {
        measurements,
        notes,
        wall_s,
    })
}

impl MeasurementReport {
    /// Records the phase in `r`, with the `N_side` of its initial void ratio.
    pub fn record(self, job: &Job, r: &mut RunResult) {
        r.n_side = n_side(job, &self.measurements);
        r.measurements = self.measurements;
        r.notes.extend(self.notes);
        r.wall_s_measure += self.wall_s;
    }
}

/// `N_side = L_eta / (v_grain (1 + e_0))^(1/3)` ([`RunResult::n_side`]), `v_grain` the
/// mean grain volume by number.
fn n_side(job: &Job, m: &Measurements) -> Option<f64> {
    if job.model != Model::Clump {
        return None;
    }
    let l_eta = match job.device_geometry() {
        DeviceGeometry::PlaneStrain { l_par, .. } => l_par,
        DeviceGeometry::Axisymmetric { r_cyl, .. } => r_cyl,
    };
    let e0 = m.void_ratio_initial_reference.or(m.void_ratio_initial)?;
    let v = job.mix().mean_volume();
    Some(l_eta / (v * (1.0 + e0)).cbrt())
}

/// Clears what only a heap has (its slope, its heap-shaped sub-volume), saying why.
fn without_heap_quantities(m: &mut Measurements) {
    let why = "no heap: the moving wall never opened";
    m.aor_deg = None;
    m.aor_std_deg = None;
    m.aor_linear = None;
    m.aor_quad = None;
    m.aor_scan.clear();
    m.aor_profile.clear();
    m.aor_jgs_deg = None;
    m.void_ratio_final = None;
    for key in ["final.aor", "final.void_ratio_subvolume"] {
        m.errors.insert(key.into(), why.into());
    }
}
