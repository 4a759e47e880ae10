//! The result of one run, as `simulate --json` prints it and the store keeps it.

use super::job::Job;
use crate::measure::Measurements;
use crate::scene::{DeviceKind, RunStatus};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One run. The measurements (`aor_deg`, `aor_std_deg`, `aor_jgs_deg`,
/// `void_ratio_initial`, ..., with their `errors` and per-method `wall_time_s`) are
/// flattened into the top level. Its JSON Schema (`JsonSchema`) is where the store's
/// result columns come from (`store::columns`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunResult {
    pub status: RunStatus,
    pub device: DeviceKind,
    /// Grains asked for (placed by the generation).
    pub n_part: usize,
    pub seed: u64,
    /// Time step, s, and the same as a fraction of `t_ref = sqrt(m_min / K_n)`.
    pub dt: f64,
    pub dt_fraction: f64,
    pub t_ref_s: f64,
    /// A Hertz–Mindlin run's Rayleigh time of its smallest contact radius, s (the reference
    /// step of EDEM and LIGGGHTS users); absent for the linear law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_rayleigh_s: Option<f64>,
    pub rho: f64,
    /// Speed of the moving wall, m/s (`None` for an instant release).
    pub wall_speed_m_s: Option<f64>,
    pub steps_generation: u64,
    pub steps_collapse: u64,
    /// Simulated time of the generation and of the collapse with the repose, s.
    pub sim_time_generation_s: f64,
    pub sim_time_s: f64,
    /// Wall-clock time of each phase, s (generation: the cache read on a hit).
    pub wall_s_generation: f64,
    pub wall_s_collapse: f64,
    pub wall_s_measure: f64,
    /// Steps per second of the collapse phase.
    pub steps_per_s: f64,
    /// `N_C = N_part S` (docs/physics.md#run-figures) with the grains at the collapse's
    /// start and `S` the collapse's steps per second.
    pub cundall_number: f64,
    /// Grains in the real container at the start of the collapse.
    pub initial_particles: usize,
    pub lost_particles: usize,
    pub remaining_particles: usize,
    /// Whether the moving wall opened and the grains could flow out to form a heap.
    pub heap_formed: bool,
    /// Grains along one side of the base, `N_side = (N_part / V_box)^(1/3) L_eta`
    /// (docs/physics.md#analyses): `L_eta` the container's `L_par` or `R_cyl`,
    /// `V_box = N_part v_grain (1 + e_0)` the volume the sample fills, `e_0` the reference
    /// (bounding-box) initial void ratio where there is one, the sub-volume one otherwise,
    /// `v_grain` the grain's volume. `None` without an initial void ratio, and for
    /// potential particles (their void ratios count their tracking spheres).
    #[serde(default)]
    pub n_side: Option<f64>,
    /// The grain (docs/physics.md#grains-as-data): its name, the hash of its geometry
    /// (the same for every description of the same grain), its members (a potential
    /// particle's tracking points) and volume, m^3, and its shape indices
    /// (docs/physics.md#shape-indices). `None` in results stored before runs recorded them.
    #[serde(default)]
    pub grain_name: Option<String>,
    #[serde(default)]
    pub grain_hash: Option<String>,
    #[serde(default)]
    pub grain_members: Option<usize>,
    #[serde(default)]
    pub grain_volume: Option<f64>,
    #[serde(default)]
    pub grain_convexity: Option<f64>,
    #[serde(default)]
    pub grain_sphericity: Option<f64>,
    #[serde(default)]
    pub grain_elongation: Option<f64>,
    #[serde(default)]
    pub grain_flatness: Option<f64>,
    #[serde(default)]
    pub grain_aspect_ratio: Option<f64>,
    /// The size classes (docs/physics.md#size-distributions): largest over smallest
    /// volume-equivalent diameter, and the table of classes with what the sample realised.
    /// Left out for one size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sizes: Option<SizesReport>,
    pub sample_from_cache: bool,
    pub sample_file: Option<String>,
    pub diagnostics: Diagnostics,
    /// Wall time of the collapse by kernel stage, s (broad-phase, pair-law, wall-law,
    /// potential, integrate, poses, checks).
    #[serde(default)]
    pub stage_s_collapse: std::collections::BTreeMap<String, f64>,
    /// Contact-list rebuilds in the collapse (removals of lost grains included).
    #[serde(default)]
    pub rebuilds_collapse: u64,
    /// The sleeping grains of the collapse (only with `sleep.enabled`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleep: Option<SleepReport>,
    /// The run's steps (generation and collapse together) at which it went on from a
    /// checkpoint, one per resume; empty for a run that was never interrupted.
    #[serde(default)]
    pub resumed_from_steps: Vec<u64>,
    /// Checkpoints of this job that were found unusable and set aside, with why.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub checkpoints_set_aside: Vec<String>,
    /// Plain statements about this result (e.g. why it has no angle).
    pub notes: Vec<String>,
    pub warnings: Vec<String>,
    #[serde(flatten)]
    pub measurements: Measurements,
    /// The filled job (kept in the jobs table, so no part of the schema).
    #[schemars(skip)]
    pub job: Job,
}

/// A run's size classes, largest first (the world's templates in order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SizesReport {
    /// What the given fractions counted: `mass` or `number`.
    pub basis: String,
    /// How a continuous law was cut into the classes (none for a table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discretisation: Option<String>,
    pub classes: Vec<SizeClassReport>,
}

/// One size class: its grain and size, its shares as asked, and what the generation placed
/// and the settled sample kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SizeClassReport {
    pub grain_name: String,
    pub grain_hash: String,
    /// Factor on the grain the class was made from.
    pub scale: f64,
    /// Diameter of the sphere of the class's volume, m.
    pub diameter_m: f64,
    pub volume_m3: f64,
    pub mass_fraction: f64,
    pub number_fraction: f64,
    /// Grains placed by the generation (the counts follow the number fractions).
    pub placed: usize,
    /// Grains of the class in the settled sample, and their share of its mass (0 before
    /// the sample exists).
    pub in_sample: usize,
    pub sample_mass_fraction: f64,
}

impl SizesReport {
    /// The classes of a job with `sizes`, before the generation.
    pub fn of(job: &Job) -> Option<Self> {
        job.sizes.as_ref()?;
        let mix = job.mix();
        let placed = mix.counts(job.n_part());
        Some(Self {
            basis: mix.basis().name().to_string(),
            discretisation: mix.discretisation().map(str::to_string),
            classes: mix
                .classes()
                .iter()
                .zip(placed)
                .map(|(c, placed)| SizeClassReport {
                    grain_name: c.grain.name().to_string(),
                    grain_hash: c.grain.hash().to_string(),
                    scale: c.scale,
                    diameter_m: c.grain.volume_diameter(),
                    volume_m3: c.grain.volume(),
                    mass_fraction: c.mass_fraction,
                    number_fraction: c.number_fraction,
                    placed,
                    in_sample: 0,
                    sample_mass_fraction: 0.0,
                })
                .collect(),
        })
    }

    /// Counts the settled sample's grains by class (`templates`: each grain's class).
    pub fn count_sample(&mut self, templates: impl Iterator<Item = u32>) {
        for c in &mut self.classes {
            c.in_sample = 0;
        }
        for t in templates {
            self.classes[t as usize].in_sample += 1;
        }
        let mass: f64 = self
            .classes
            .iter()
            .map(|c| c.in_sample as f64 * c.volume_m3)
            .sum();
        for c in &mut self.classes {
            c.sample_mass_fraction = if mass > 0.0 {
                c.in_sample as f64 * c.volume_m3 / mass
            } else {
                0.0
            };
        }
    }
}

/// The fields of a result that depend on the machine, the file system or the run's
/// history, not on the physics: wall-clock times, speeds derived from them, where the
/// sample came from, and the resumes from checkpoints.
pub const MACHINE_FIELDS: [&str; 11] = [
    "wall_s_generation",
    "wall_s_collapse",
    "wall_s_measure",
    "steps_per_s",
    "cundall_number",
    "wall_time_s",
    "stage_s_collapse",
    "sample_from_cache",
    "sample_file",
    "resumed_from_steps",
    "checkpoints_set_aside",
];

impl RunResult {
    /// The result as JSON without its [`MACHINE_FIELDS`]: what two runs of one job must
    /// agree on bit for bit, on any machine and any number of threads.
    pub fn physics(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("plain data");
        let o = v.as_object_mut().expect("a result is an object");
        for k in MACHINE_FIELDS {
            o.remove(k);
        }
        v
    }
}

/// How each phase ended: enough to see why a run is `not_settled` or `unstable`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Diagnostics {
    /// The phase the run ended in: `generation` or `collapse`.
    pub phase: String,
    pub generation_ke_ratio: Option<f64>,
    pub generation_unbalanced: Option<f64>,
    /// When the moving wall finished (collapse time), s.
    pub wall_finished_at_s: Option<f64>,
    pub wall_travel_m: Option<f64>,
    pub wall_removed: bool,
    pub kinetic_end_j: Option<f64>,
    pub kinetic_peak_j: Option<f64>,
    pub ke_ratio: Option<f64>,
    pub unbalanced: Option<f64>,
    pub unstable_step: Option<u64>,
    pub unstable_reason: Option<String>,
    /// The overlap limit of both phases, as a fraction of the smaller radius
    /// (docs/physics.md#unstable-runs).
    #[serde(default)]
    pub overlap_limit: Option<f64>,
    /// The largest overlap of the generation and of the collapse, as a fraction of the
    /// smaller radius (the kernel stops a run beyond `overlap_limit`).
    #[serde(default)]
    pub peak_overlap_generation: Option<f64>,
    #[serde(default)]
    pub peak_overlap_collapse: Option<f64>,
    /// The energy-balance error at the end of the generation and of the collapse, as a
    /// fraction of its scale (peak mechanical energy, dissipated energy and the walls' work;
    /// the kernel stops a run beyond `stability.energy_growth_tolerance`).
    #[serde(default)]
    pub energy_error_generation: Option<f64>,
    #[serde(default)]
    pub energy_error_end: Option<f64>,
}

/// What the sleep switch did in the collapse and repose.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SleepReport {
    /// Share of the grain-steps spent asleep.
    pub asleep_fraction: f64,
    pub fell_asleep: u64,
    pub woken: u64,
    /// Grains asleep at the end.
    pub asleep_end: usize,
    /// The rule's thresholds: calm speed, m/s, and calm steps.
    pub speed_m_s: f64,
    pub calm_steps: u32,
}
