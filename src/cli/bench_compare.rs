//! `aor-campaign bench compare`: medians and ratios against LAMMPS and YADE, one run.

use crate::bench::compare::{
    REFERENCE_SPHERES, default_reference, lammps_packing, lammps_static, median, ours_run,
    ours_static, preflight, yade_run,
};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// Folder holding the reference scenes (`lammps/`, `yade/`) [default: `benches/reference`
    /// under the current folder when it is there, else the repository's own copy]
    #[arg(
        long,
        value_name = "DIR",
        long_help = concat!(
            "Folder holding the reference scenes (`lammps/in.clumps`, `lammps/tetra4.mol`, ",
            "`yade/plane_strain.py`).\n\n[default: `benches/reference` under the current ",
            "folder when it is there, else the copy in the source tree this program was ",
            "built from: ",
            env!("CARGO_MANIFEST_DIR"),
            "/benches/reference]"
        )
    )]
    pub(super) reference: Option<std::path::PathBuf>,
    /// Rounds; each runs every code once (YADE with seed = round).
    #[arg(long, default_value_t = 3)]
    pub(super) repeat: usize,
    /// Leave YADE out (then `yade` and `yade/plane_strain.py` are not needed).
    #[arg(long)]
    pub(super) skip_yade: bool,
    /// Leave LAMMPS out (then `lmp` and the `lammps/` scene are not needed).
    #[arg(long)]
    pub(super) skip_lammps: bool,
    /// Skip our full plane-strain runs (keep the packing figure only).
    #[arg(long)]
    pub(super) skip_runs: bool,
}

/// One figure's samples per code.
#[derive(Default)]
struct Figure {
    ours: Vec<f64>,
    lammps: Vec<f64>,
    yade: Vec<f64>,
}

pub fn run(a: &CompareArgs) -> anyhow::Result<ExitCode> {
    let reference = a.reference.clone().unwrap_or_else(default_reference);
    // Programs and scenes first: a missing one stops the command before any settling.
    preflight(
        &reference,
        a.reference.is_some(),
        !a.skip_yade,
        !a.skip_lammps,
    )?;
    // The reference codes run in a scratch folder: make the reference path absolute (the
    // check above found what is needed in it, so this fails only when nothing is).
    let reference = std::fs::canonicalize(&reference).unwrap_or(reference);
    if !(a.skip_yade && a.skip_lammps) {
        eprintln!("reference scenes: {}", reference.display());
    }
    let work = std::env::temp_dir().join(format!("aor-bench-compare-{}", std::process::id()));
    std::fs::create_dir_all(&work)?;
    eprintln!("settling our copy of the LAMMPS packing (2,150 clumps) ...");
    let mut packing = lammps_packing(1)?;
    let names = [
        "dense packing, sphere-steps/s",
        "collapse, sphere-steps/s",
        "generation wall time, s",
        "collapse wall time, s",
        "whole run wall time, s",
    ];
    let mut figs: Vec<Figure> = names.iter().map(|_| Figure::default()).collect();
    let mut physics = Vec::new();
    for round in 1..=a.repeat {
        eprintln!("round {round}/{}", a.repeat);
        figs[0].ours.push(ours_static(&mut packing, 2000)?);
        if !a.skip_lammps {
            figs[0]
                .lammps
                .push(lammps_static(&reference.join("lammps"), &work)?);
        }
        if !a.skip_yade {
            let y = yade_run(&reference.join("yade"), &work, round as u64)?;
            let f = |k: &str| y[k].as_f64().unwrap_or(f64::NAN);
            let spheres = f("n_spheres");
            figs[0].yade.push(f("iter_per_s_static") * spheres);
            figs[1].yade.push(f("iter_per_s_collapse") * spheres);
            figs[2].yade.push(f("wall_seconds_generation"));
            figs[3].yade.push(f("wall_seconds_collapse"));
            figs[4]
                .yade
                .push(f("wall_seconds_generation") + f("wall_seconds_collapse"));
            physics.push(format!(
                "YADE seed {round}: AOR {:.2} ± {:.2}°, lost {}, Z clump pairs {:.3}; generation {:.1} s, collapse {:.1} s",
                f("aor_deg"),
                f("aor_std_deg"),
                y["lost_particles"],
                f("coordination_number"),
                f("wall_seconds_generation"),
                f("wall_seconds_collapse")
            ));
        }
        if !a.skip_runs {
            let (r, total) = ours_run(round as u64)?;
            figs[1]
                .ours
                .push(r.steps_per_s * 4.0 * r.initial_particles as f64);
            figs[2].ours.push(r.wall_s_generation);
            figs[3].ours.push(r.wall_s_collapse);
            figs[4].ours.push(total);
            physics.push(format!(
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
    }
    println!(
        "1 thread each, medians of {} rounds (packing: {} spheres)",
        a.repeat, REFERENCE_SPHERES
    );
    println!(
        "| figure | ours | LAMMPS | YADE | ours/LAMMPS | ours/YADE |\n|---|---|---|---|---|---|"
    );
    for (name, f) in names.iter().zip(&figs) {
        let (o, l, y) = (median(&f.ours), median(&f.lammps), median(&f.yade));
        // For times, the speed ratio is theirs over ours.
        let ratio = |other: f64| {
            if name.ends_with(", s") {
                other / o
            } else {
                o / other
            }
        };
        println!(
            "| {name} | {o:.4e} | {l:.4e} | {y:.4e} | {:.2} | {:.2} |",
            ratio(l),
            ratio(y)
        );
    }
    println!("(ratios are speed-ups of ours: > 1 means ours is faster)");
    for p in physics {
        println!("{p}");
    }
    let _ = std::fs::remove_dir_all(&work);
    Ok(ExitCode::SUCCESS)
}
