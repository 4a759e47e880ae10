//! The rounds of `bench compare`: each code once per round, alternately (ours on the
//! packing, LAMMPS, YADE with seed = round, our full run), into one sample per figure and
//! code; then the medians table, with the ratios as speed-ups of ours, and each run's
//! physics in one line.

use super::compare::{
    REFERENCE_SPHERES, lammps_packing, lammps_static, median, ours_run, ours_static, yade_run,
};
use crate::dem::World;
use crate::run::RunResult;
use std::fmt::Write;
use std::path::PathBuf;

/// The figures compared, in the table's order; a name ending in ", s" is a time.
pub const FIGURES: [&str; 5] = [
    "dense packing, sphere-steps/s",
    "collapse, sphere-steps/s",
    "generation wall time, s",
    "collapse wall time, s",
    "whole run wall time, s",
];

/// What a comparison runs: `reference` holds the scenes (`lammps/`, `yade/`), the
/// reference codes run in `work`.
pub struct Rounds {
    pub reference: PathBuf,
    pub work: PathBuf,
    pub repeat: usize,
    pub yade: bool,
    pub lammps: bool,
    /// Our full plane-strain runs (without them, the packing figure only).
    pub runs: bool,
}

/// One figure's samples per code.
#[derive(Default)]
struct Samples {
    ours: Vec<f64>,
    lammps: Vec<f64>,
    yade: Vec<f64>,
}

/// The rounds' samples, one per figure of [`FIGURES`], and each run's physics line.
pub struct Comparison {
    repeat: usize,
    figures: Vec<Samples>,
    physics: Vec<String>,
}

/// Settles our copy of the LAMMPS packing once, then runs the rounds.
pub fn run_rounds(r: &Rounds) -> anyhow::Result<Comparison> {
    eprintln!("settling our copy of the LAMMPS packing (2,150 clumps) ...");
    let mut packing = lammps_packing(1)?;
    let mut c = Comparison {
        repeat: r.repeat,
        figures: FIGURES.iter().map(|_| Samples::default()).collect(),
        physics: Vec::new(),
    };
    for round in 1..=r.repeat {
        eprintln!("round {round}/{}", r.repeat);
        round_of(r, round, &mut packing, &mut c)?;
    }
    Ok(c)
}

/// One round: every code once.
fn round_of(
    r: &Rounds,
    round: usize,
    packing: &mut World,
    c: &mut Comparison,
) -> anyhow::Result<()> {
    c.figures[0].ours.push(ours_static(packing, 2000)?);
    if r.lammps {
        c.figures[0]
            .lammps
            .push(lammps_static(&r.reference.join("lammps"), &r.work)?);
    }
    if r.yade {
        let y = yade_run(&r.reference.join("yade"), &r.work, round as u64)?;
        c.add_yade(round, &y);
    }
    if r.runs {
        let (run, total) = ours_run(round as u64)?;
        c.add_ours(round, &run, total);
    }
    Ok(())
}

impl Comparison {
    /// YADE's figures from its JSON summary (NaN for a missing key).
    fn add_yade(&mut self, round: usize, y: &serde_json::Value) {
        let f = |k: &str| y[k].as_f64().unwrap_or(f64::NAN);
        let spheres = f("n_spheres");
        let figs = &mut self.figures;
        figs[0].yade.push(f("iter_per_s_static") * spheres);
        figs[1].yade.push(f("iter_per_s_collapse") * spheres);
        figs[2].yade.push(f("wall_seconds_generation"));
        figs[3].yade.push(f("wall_seconds_collapse"));
        figs[4]
            .yade
            .push(f("wall_seconds_generation") + f("wall_seconds_collapse"));
        self.physics.push(format!(
            "YADE seed {round}: AOR {:.2} ± {:.2}°, lost {}, Z clump pairs {:.3}; generation {:.1} s, collapse {:.1} s",
            f("aor_deg"),
            f("aor_std_deg"),
            y["lost_particles"],
            f("coordination_number"),
            f("wall_seconds_generation"),
            f("wall_seconds_collapse")
        ));
    }

    /// Our full run's figures; `total`: its wall time, s.
    fn add_ours(&mut self, round: usize, r: &RunResult, total: f64) {
        let figs = &mut self.figures;
        figs[1]
            .ours
            .push(r.steps_per_s * 4.0 * r.initial_particles as f64);
        figs[2].ours.push(r.wall_s_generation);
        figs[3].ours.push(r.wall_s_collapse);
        figs[4].ours.push(total);
        self.physics.push(format!(
            "ours seed {round}: {:?}, AOR {:.2} ± {:.2}°, lost {}, Z clump pairs {}; generation {:.1} s ({} steps), collapse {:.1} s ({} steps), whole {total:.1} s",
            r.status,
            r.measurements.aor_deg.unwrap_or(f64::NAN),
            r.measurements.aor_std_deg.unwrap_or(f64::NAN),
            r.lost_particles,
            r.measurements
                .coordination_final_pairs
                .map_or("-".into(), |z| format!("{z:.3}")),
            r.wall_s_generation,
            r.steps_generation,
            r.wall_s_collapse,
            r.steps_collapse
        ));
    }

    /// The medians table (Markdown) with the ratios, then the physics lines; each line
    /// ends with a newline.
    pub fn report(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "1 thread each, medians of {} rounds (packing: {} spheres)",
            self.repeat, REFERENCE_SPHERES
        );
        out.push_str(
            "| figure | ours | LAMMPS | YADE | ours/LAMMPS | ours/YADE |\n|---|---|---|---|---|---|\n",
        );
        for (name, f) in FIGURES.iter().zip(&self.figures) {
            let (o, l, y) = (median(&f.ours), median(&f.lammps), median(&f.yade));
            // For times, the speed ratio is theirs over ours.
            let ratio = |other: f64| {
                if name.ends_with(", s") {
                    other / o
                } else {
                    o / other
                }
            };
            let _ = writeln!(
                out,
                "| {name} | {o:.4e} | {l:.4e} | {y:.4e} | {:.2} | {:.2} |",
                ratio(l),
                ratio(y)
            );
        }
        out.push_str("(ratios are speed-ups of ours: > 1 means ours is faster)\n");
        for p in &self.physics {
            let _ = writeln!(out, "{p}");
        }
        out
    }
}
