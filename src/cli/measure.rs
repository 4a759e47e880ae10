//! `aor-campaign measure STATE`: re-measure a saved state with chosen method parameters and
//! print the measurements as JSON, without re-simulating.

use crate::measure::{
    CrossCheck, MeasureSettings, Measurements, StateKind, cross_check, measure_heap, read_state,
};
use anyhow::Context;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct MeasureArgs {
    /// The state file (a cached sample or an end state).
    pub state: PathBuf,
    /// Which state it is: decides the sub-volume's shape and which quantities are measured.
    #[arg(long, value_enum, default_value_t = StateKind::Final)]
    pub kind: StateKind,
    /// A JSON file with a `measure` settings block; the flags below override it.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// Sub-volume factor C in (0.5, 1].
    #[arg(long)]
    pub c: Option<f64>,
    /// Monte Carlo points per cut particle (sub-volume method).
    #[arg(long)]
    pub n_mc: Option<usize>,
    /// Monte Carlo points per tetrahedron (tetrahedra method).
    #[arg(long)]
    pub tet_n_mc: Option<usize>,
    /// x~_min of the AOR window, in grain diameters.
    #[arg(long)]
    pub x_min_d: Option<f64>,
    /// x~_max of the AOR window as a fraction of x~_box.
    #[arg(long)]
    pub x_max_frac: Option<f64>,
    /// Base seed of the Monte Carlo estimates.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also check an initial sample's void ratio by a direct count in central cubes and by
    /// its mean surface height (docs/physics.md#void-ratio); adds `cross_check` to the output.
    #[arg(long)]
    pub cross_check: bool,
    /// Widths of the central cubes, m (default 0.4, 0.6 and 0.8 of the sample's smallest
    /// extent).
    #[arg(long, value_delimiter = ',', requires = "cross_check")]
    pub cube_widths: Vec<f64>,
    /// Points counted in each cube.
    #[arg(long, default_value_t = 400_000, requires = "cross_check")]
    pub cube_points: usize,
}

/// What `measure` prints: the measurements, and the cross-check when asked for.
#[derive(serde::Serialize)]
struct Output {
    #[serde(flatten)]
    measurements: Measurements,
    #[serde(skip_serializing_if = "Option::is_none")]
    cross_check: Option<CrossCheck>,
}

impl MeasureArgs {
    /// The settings file (or the defaults) with the flags applied.
    pub fn settings(&self) -> anyhow::Result<MeasureSettings> {
        let mut s: MeasureSettings = match &self.settings {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading the settings file {}", path.display()))?;
                serde_json::from_str(&text).with_context(|| {
                    format!("{} is not a valid measure settings block", path.display())
                })?
            }
            None => MeasureSettings::default(),
        };
        if let Some(c) = self.c {
            s.subvolume_c = c;
        }
        if let Some(n) = self.n_mc {
            s.n_mc = n;
        }
        if let Some(n) = self.tet_n_mc {
            s.tet_n_mc = n;
        }
        if let Some(x) = self.x_min_d {
            s.x_min_clump_diameters = x;
        }
        if let Some(x) = self.x_max_frac {
            s.x_max_frac = x;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        Ok(s)
    }
}

pub fn run(args: &MeasureArgs) -> anyhow::Result<()> {
    let settings = args.settings()?;
    let snapshot = read_state(&args.state)?;
    if args.cross_check && args.kind != StateKind::Initial {
        anyhow::bail!("--cross-check is for initial samples: pass --kind initial");
    }
    let output = Output {
        measurements: measure_heap(&snapshot, &settings, args.kind),
        cross_check: args.cross_check.then(|| {
            cross_check(
                &snapshot,
                &args.cube_widths,
                args.cube_points,
                settings.seed,
            )
        }),
    };
    println!("{}", serde_json::to_string_pretty(&output)?);
    Ok(())
}
