//! The stopping rules (docs/physics.md#stopping-rules), every threshold a parameter (the
//! job's `stop` block).

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopRules {
    /// Steps between two checks of a stopping rule.
    pub check_interval_steps: u64,
    /// Cundall's local damping coefficient during generation, in `[0, 1)`. Default 0.02: the
    /// study does not give its coefficient, and 0.02 reproduces its plane-strain samples at
    /// rho 10,000 and 1,111; 0.3 gives samples 0.2 looser (docs/physics.md#initial-void-ratio).
    pub generation_damping: f64,
    /// Whether that damping also acts on a grain in free fall (touching nothing), where it
    /// lowers gravity's net pull to `(1 - generation_damping) g`; left out of the job, and
    /// so of its key, while it is the default `true`.
    #[serde(skip_serializing_if = "is_true")]
    pub generation_damping_in_flight: bool,
    /// Generation: no stop before this simulated time, s.
    pub generation_min_time_s: f64,
    /// Generation is settled when the kinetic energy is below this fraction of its peak...
    pub generation_ke_ratio: f64,
    /// ...or the unbalanced-force ratio is below this...
    pub generation_unbalanced: f64,
    /// ...with the kinetic energy below this fraction of its peak.
    pub generation_ke_ratio_unbalanced: f64,
    /// Generation not settled after this simulated time fails the run as `not_settled`, s.
    pub generation_max_time_s: f64,
    /// Repose: no stop before this simulated time after the moving wall finished, s.
    pub repose_min_time_s: f64,
    pub repose_ke_ratio: f64,
    pub repose_unbalanced: f64,
    pub repose_ke_ratio_unbalanced: f64,
    /// A heap not at rest this long after the wall finished is `not_settled`, s.
    pub repose_max_time_s: f64,
}

impl Default for StopRules {
    fn default() -> Self {
        Self {
            check_interval_steps: 1000,
            generation_damping: 0.02,
            generation_damping_in_flight: true,
            generation_min_time_s: 0.3,
            generation_ke_ratio: 1e-6,
            generation_unbalanced: 0.01,
            generation_ke_ratio_unbalanced: 1e-3,
            generation_max_time_s: 10.0,
            repose_min_time_s: 0.5,
            repose_ke_ratio: 1e-6,
            repose_unbalanced: 0.01,
            repose_ke_ratio_unbalanced: 1e-4,
            repose_max_time_s: 10.0,
        }
    }
}

fn is_true(b: &bool) -> bool {
    *b
}

/// A state at rest by the rule: `ke < ratio peak`, or `unbalanced < u` with `ke < ratio_u peak`.
pub fn at_rest(ke: f64, peak: f64, unbalanced: f64, ratio: f64, u: f64, ratio_u: f64) -> bool {
    ke < ratio * peak || (unbalanced < u && ke < ratio_u * peak)
}

impl StopRules {
    /// Checks every value; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.check_interval_steps == 0 {
            return Err("stop.check_interval_steps must be at least 1, got 0".into());
        }
        if !(0.0..1.0).contains(&self.generation_damping) {
            return Err(format!(
                "stop.generation_damping must lie in [0, 1), got {}",
                self.generation_damping
            ));
        }
        for (name, v) in [
            ("generation_min_time_s", self.generation_min_time_s),
            ("generation_ke_ratio", self.generation_ke_ratio),
            ("generation_unbalanced", self.generation_unbalanced),
            (
                "generation_ke_ratio_unbalanced",
                self.generation_ke_ratio_unbalanced,
            ),
            ("generation_max_time_s", self.generation_max_time_s),
            ("repose_min_time_s", self.repose_min_time_s),
            ("repose_ke_ratio", self.repose_ke_ratio),
            ("repose_unbalanced", self.repose_unbalanced),
            (
                "repose_ke_ratio_unbalanced",
                self.repose_ke_ratio_unbalanced,
            ),
            ("repose_max_time_s", self.repose_max_time_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("stop.{name} must be a finite number >= 0, got {v}"));
            }
        }
        if self.generation_max_time_s < self.generation_min_time_s {
            return Err(format!(
                "stop.generation_max_time_s ({}) must not be below stop.generation_min_time_s ({})",
                self.generation_max_time_s, self.generation_min_time_s
            ));
        }
        if self.repose_max_time_s < self.repose_min_time_s {
            return Err(format!(
                "stop.repose_max_time_s ({}) must not be below stop.repose_min_time_s ({})",
                self.repose_max_time_s, self.repose_min_time_s
            ));
        }
        Ok(())
    }
}
