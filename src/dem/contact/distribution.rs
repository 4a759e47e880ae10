//! Distributions of contact properties, given as data (docs/physics.md#contact-properties).

use rand::RngExt;
use rand_distr::Distribution as _;
use serde::{Deserialize, Serialize};

/// A scalar distribution: `{"fixed": v}`, `{"normal": {"mean", "std", "truncate_sigma"}}`,
/// `{"uniform": [lo, hi]}` or `{"empirical": [v1, v2, ...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    Fixed(f64),
    Normal(NormalSpec),
    Uniform([f64; 2]),
    Empirical(Vec<f64>),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    pub mean: f64,
    pub std: f64,
    /// Values outside `mean ± truncate_sigma * std` are drawn again.
    #[serde(default = "default_truncate")]
    pub truncate_sigma: f64,
}

fn default_truncate() -> f64 {
    2.0
}

impl Distribution {
    pub fn normal(mean: f64, std: f64, truncate_sigma: f64) -> Self {
        Self::Normal(NormalSpec {
            mean,
            std,
            truncate_sigma,
        })
    }

    /// Checks the parameters; the message names the offending one.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |v: f64, what: &str| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{what} must be a finite number, got {v}"))
            }
        };
        match self {
            Self::Fixed(v) => finite(*v, "fixed"),
            Self::Normal(n) => {
                finite(n.mean, "normal.mean")?;
                finite(n.std, "normal.std")?;
                if n.std < 0.0 {
                    return Err(format!("normal.std must be >= 0, got {}", n.std));
                }
                if n.truncate_sigma.is_nan() || n.truncate_sigma <= 0.0 {
                    return Err(format!(
                        "normal.truncate_sigma must be > 0, got {}",
                        n.truncate_sigma
                    ));
                }
                Ok(())
            }
            Self::Uniform([lo, hi]) => {
                finite(*lo, "uniform[0]")?;
                finite(*hi, "uniform[1]")?;
                if lo > hi {
                    return Err(format!("uniform needs lo <= hi, got [{lo}, {hi}]"));
                }
                Ok(())
            }
            Self::Empirical(v) => {
                if v.is_empty() {
                    return Err("empirical needs at least one value".into());
                }
                v.iter().try_for_each(|x| finite(*x, "empirical value"))
            }
        }
    }

    /// The distribution's mean (used e.g. for `phi_gen`'s default and for time-step estimates).
    pub fn mean(&self) -> f64 {
        match self {
            Self::Fixed(v) => *v,
            Self::Normal(n) => n.mean,
            Self::Uniform([lo, hi]) => 0.5 * (lo + hi),
            Self::Empirical(v) => v.iter().sum::<f64>() / v.len() as f64,
        }
    }

    /// Smallest value a draw can take.
    pub fn min(&self) -> f64 {
        match self {
            Self::Fixed(v) => *v,
            Self::Normal(n) => n.mean - n.truncate_sigma * n.std,
            Self::Uniform([lo, _]) => *lo,
            Self::Empirical(v) => v.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }

    /// Largest value a draw can take.
    pub fn max(&self) -> f64 {
        match self {
            Self::Fixed(v) => *v,
            Self::Normal(n) => n.mean + n.truncate_sigma * n.std,
            Self::Uniform([_, hi]) => *hi,
            Self::Empirical(v) => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    pub fn sample<R: rand::Rng>(&self, rng: &mut R) -> f64 {
        match self {
            Self::Fixed(v) => *v,
            Self::Normal(n) => {
                if n.std == 0.0 {
                    return n.mean;
                }
                let normal = rand_distr::Normal::new(n.mean, n.std).expect("validated");
                let half_width = n.truncate_sigma * n.std;
                loop {
                    let v = normal.sample(rng);
                    if (v - n.mean).abs() <= half_width {
                        return v;
                    }
                }
            }
            Self::Uniform([lo, hi]) => {
                if lo == hi {
                    *lo
                } else {
                    rng.random_range(*lo..*hi)
                }
            }
            Self::Empirical(v) => v[rng.random_range(0..v.len())],
        }
    }
}
