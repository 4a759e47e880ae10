//! The kernel's verification cases (`aor-campaign verify`): each checks the physics against
//! an analytic solution, a reference value of the study (docs/physics.md) or an invariant,
//! and says its tolerance. The same cases run in `cargo test --release` (tests/verify.rs).

mod collisions;
mod fixtures;
mod hertz_cases;
mod invariants;
mod potential_cases;
pub mod pp_poses;
mod shape_cases;
mod static_cases;
mod step_cases;

pub use hertz_cases::sphere_on_sphere;
use serde::Serialize;

/// One row of the verification table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CaseResult {
    pub case: String,
    pub expected: f64,
    pub measured: f64,
    /// Relative unless `detail` says otherwise.
    pub tolerance: f64,
    pub pass: bool,
    /// What was compared, and figures reported alongside (not tested).
    pub detail: String,
}

impl CaseResult {
    /// A relative comparison `|measured - expected| <= tolerance * |expected|`.
    pub fn relative(
        case: &str,
        expected: f64,
        measured: f64,
        tolerance: f64,
        detail: String,
    ) -> Self {
        let pass = (measured - expected).abs() <= tolerance * expected.abs();
        Self {
            case: case.into(),
            expected,
            measured,
            tolerance,
            pass,
            detail,
        }
    }
}

type CaseFn = fn() -> CaseResult;

/// Every case, in the order of the table.
pub const CASES: &[(&str, CaseFn)] = &[
    ("clump-volume", shape_cases::clump_volume),
    ("clump-inertia", shape_cases::clump_inertia),
    ("clump-surface", shape_cases::clump_surface),
    ("clump-convexity", shape_cases::clump_convexity),
    ("clump-sphericity", shape_cases::clump_sphericity),
    ("restitution-exact", collisions::restitution_exact),
    ("restitution-ratio", collisions::restitution_ratio),
    ("contact-duration", collisions::contact_duration),
    ("elastic-energy", collisions::elastic_energy),
    ("hertz-impact-spheres", hertz_cases::hertz_impact_spheres),
    ("hertz-impact-plane", hertz_cases::hertz_impact_plane),
    ("hertz-restitution", hertz_cases::hertz_restitution),
    (
        "hertz-oblique-resultant",
        hertz_cases::hertz_oblique_resultant,
    ),
    ("hertz-oblique-normal", hertz_cases::hertz_oblique_normal),
    ("rest-overlap", static_cases::rest_overlap),
    ("incline-stick-slip", static_cases::incline_stick_slip),
    ("free-rotation", invariants::free_rotation),
    ("energy-balance", invariants::energy_balance),
    ("determinism", invariants::determinism),
    ("unstable-step", invariants::unstable_step),
    (
        "clump-collision-rotation",
        step_cases::clump_collision_rotation,
    ),
    ("dense-packing-drift", step_cases::dense_packing_drift),
    ("pp-sphere-collision", potential_cases::pp_sphere_collision),
    (
        "pp-minimax-brute-force",
        potential_cases::pp_minimax_brute_force,
    ),
    ("pp-solver-failures", potential_cases::pp_solver_failures),
];

/// Runs the named case.
pub fn run_case(name: &str) -> Option<CaseResult> {
    CASES.iter().find(|(n, _)| *n == name).map(|(_, f)| f())
}

/// Runs every case whose name contains `filter` (all when empty).
pub fn run_all(filter: &str) -> Vec<CaseResult> {
    CASES
        .iter()
        .filter(|(n, _)| n.contains(filter))
        .map(|(_, f)| f())
        .collect()
}
