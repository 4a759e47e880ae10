//! `aor-campaign bench compare`: medians and ratios against LAMMPS and YADE, one run.

use crate::bench::compare::{default_reference, preflight};
use crate::bench::compare_rounds::{Rounds, run_rounds};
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
    let comparison = run_rounds(&Rounds {
        reference,
        work: work.clone(),
        repeat: a.repeat,
        yade: !a.skip_yade,
        lammps: !a.skip_lammps,
        runs: !a.skip_runs,
    })?;
    print!("{}", comparison.report());
    let _ = std::fs::remove_dir_all(&work);
    Ok(ExitCode::SUCCESS)
}
