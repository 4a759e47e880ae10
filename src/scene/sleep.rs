//! The job's `sleep` block: the switch for sleeping grains in the collapse and repose
//! (the kernel's `world::sleep`), with thresholds in the scene's own units.

use crate::dem::SleepRule;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SleepSpec {
    /// Off by default: every grain is integrated every step.
    pub enabled: bool,
    /// A grain is calm below this speed, as a fraction of `sqrt(g d)` with `d` the clump's
    /// circumscribed diameter (0.31 m/s for the study's grain).
    pub speed_ratio: f64,
    /// A grain and the grains it touches must have been calm this long before it sleeps, s.
    pub calm_time_s: f64,
}

impl Default for SleepSpec {
    fn default() -> Self {
        Self {
            enabled: false,
            speed_ratio: 3e-3,
            calm_time_s: 0.02,
        }
    }
}

impl SleepSpec {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks every value; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.speed_ratio.is_finite() && self.speed_ratio > 0.0) {
            return Err(format!(
                "sleep.speed_ratio must be a positive number, got {}",
                self.speed_ratio
            ));
        }
        if !(self.calm_time_s.is_finite() && self.calm_time_s > 0.0) {
            return Err(format!(
                "sleep.calm_time_s must be a positive number of seconds, got {}",
                self.calm_time_s
            ));
        }
        Ok(())
    }

    /// The kernel's rule for grains of circumscribed radius `r_clump` under gravity `g`
    /// stepped by `dt`; `None` when switched off.
    pub fn rule(&self, r_clump: f64, g: f64, dt: f64) -> Option<SleepRule> {
        self.enabled.then(|| SleepRule {
            speed: self.speed_ratio * (g.abs() * 2.0 * r_clump).sqrt(),
            calm_steps: (self.calm_time_s / dt).ceil().clamp(1.0, u32::MAX as f64) as u32,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_in_scene_units() {
        let on = SleepSpec {
            enabled: true,
            ..SleepSpec::default()
        };
        let r = on.rule(0.005, -9.81, 1e-4).unwrap();
        assert!((r.speed - 3e-3 * (9.81f64 * 0.01).sqrt()).abs() < 1e-15);
        assert_eq!(r.calm_steps, 200);
        assert_eq!(SleepSpec::default().rule(0.005, 9.81, 1e-4), None);
    }

    #[test]
    fn bad_values_name_the_field() {
        let bad = SleepSpec {
            speed_ratio: -1.0,
            ..SleepSpec::default()
        };
        assert!(bad.validate().unwrap_err().contains("sleep.speed_ratio"));
        let bad = SleepSpec {
            calm_time_s: f64::NAN,
            ..SleepSpec::default()
        };
        assert!(bad.validate().unwrap_err().contains("sleep.calm_time_s"));
    }
}
