//! The kernel's two stability checks, as a job sets them (the job's `stability` block,
//! docs/physics.md#time-step): an overlap limit, checked every step, and an energy-balance
//! limit, checked every `check_interval` steps. Either stops a run as `unstable`.

use crate::dem::Params;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StabilityChecks {
    /// An overlap beyond this fraction of the smaller radius stops the run.
    pub max_overlap_fraction: f64,
    /// Energy gained beyond the balance, as a fraction of the energy scale (peak mechanical
    /// energy, dissipated energy and the walls' work), that stops the run; `null` leaves the
    /// overlap limit alone.
    pub energy_growth_tolerance: Option<f64>,
}

impl Default for StabilityChecks {
    fn default() -> Self {
        let p = Params::default();
        Self {
            max_overlap_fraction: p.max_overlap_fraction,
            energy_growth_tolerance: Some(p.energy_growth_tolerance),
        }
    }
}

impl StabilityChecks {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks every value; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let o = self.max_overlap_fraction;
        if !(o > 0.0 && o <= 1.0) {
            return Err(format!(
                "stability.max_overlap_fraction must lie in (0, 1], got {o}"
            ));
        }
        if let Some(t) = self.energy_growth_tolerance
            && !(t.is_finite() && t > 0.0)
        {
            return Err(format!(
                "stability.energy_growth_tolerance must be a positive number or null, got {t}"
            ));
        }
        Ok(())
    }

    /// Sets the kernel's limits.
    pub fn apply(&self, params: &mut Params) {
        params.max_overlap_fraction = self.max_overlap_fraction;
        params.energy_growth_tolerance = self.energy_growth_tolerance.unwrap_or(f64::INFINITY);
    }
}
