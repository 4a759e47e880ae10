//! The method parameters of every measurement: the `measure` block of a job.

use serde::{Deserialize, Serialize};

/// Which state is measured; it decides the sub-volume's shape (docs/physics.md#void-ratio).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum StateKind {
    /// The settled box (or cylinder) sample before the collapse: a box sub-volume.
    Initial,
    /// The heap at rest: a half-parallelepiped (plane strain) or a cone (axisymmetric).
    Final,
}

/// Parameters of the measurements, with the defaults of docs/physics.md#measurements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeasureSettings {
    /// `x~_min` in grain diameters (0.32 d_clump drops only the grains held by the ridge/rim).
    pub x_min_clump_diameters: f64,
    /// `x~_max / x~_box` of the AOR fit window (1 = the whole container).
    pub x_max_frac: f64,
    /// The `x~_max / x~_box` values of the window scan.
    pub scan_fractions: Vec<f64>,
    /// Sub-volume factor `C` in (0.5, 1].
    pub subvolume_c: f64,
    /// Monte Carlo points per boundary particle in the sub-volume method.
    pub n_mc: usize,
    /// Monte Carlo points per tetrahedron in the tetrahedra method.
    pub tet_n_mc: usize,
    /// Whether to run the tetrahedra method at all (its Delaunay triangulation is most of
    /// the measuring time); left out of the job's JSON, and so of its key, while true.
    #[serde(skip_serializing_if = "is_true")]
    pub tetrahedra: bool,
    /// Azimuths of the axisymmetric JGS method.
    pub jgs_directions: usize,
    /// Base seed of every Monte Carlo estimate (results do not depend on the thread count).
    pub seed: u64,
}

impl Default for MeasureSettings {
    fn default() -> Self {
        Self {
            x_min_clump_diameters: 0.32,
            x_max_frac: 1.0,
            scan_fractions: (6..=20).map(|i| f64::from(i) * 0.05).collect(),
            subvolume_c: 0.8,
            n_mc: 100,
            tet_n_mc: 100,
            tetrahedra: true,
            jgs_directions: 360,
            seed: 0,
        }
    }
}

fn is_true(b: &bool) -> bool {
    *b
}
