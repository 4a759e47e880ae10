//! The continuous size laws (docs/physics.md#size-distributions) and how they are cut into
//! classes: `bins` intervals equal in `ln d` over `[min, max]`, each class at its interval's
//! geometric midpoint with the law's share of the interval, renormalised over `[min, max]`
//! (the law truncated there).

use super::spec::positive;
use serde_json::{Map, Value, json};
use statrs::function::erf::erf;

/// A cumulative size law `F(d)`, the fraction (of the basis) of grains smaller than `d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// `ln d` normal with median `median` and standard deviation `sigma`.
    LogNormal { median: f64, sigma: f64 },
    /// Rosin–Rammler (Weibull): `F(d) = 1 - exp(-(d / d63)^n)`.
    RosinRammler { d63: f64, n: f64 },
}

impl Law {
    /// Reads `law` and its parameters from a `sizes` object (`at` names it).
    pub fn from_object(o: &Map<String, Value>, at: &str) -> Result<Self, String> {
        match o.get("law") {
            Some(Value::String(s)) if s == "log-normal" => Ok(Self::LogNormal {
                median: positive(o, "median", at)?,
                sigma: positive(o, "sigma", at)?,
            }),
            Some(Value::String(s)) if s == "rosin-rammler" => Ok(Self::RosinRammler {
                d63: positive(o, "d63", at)?,
                n: positive(o, "n", at)?,
            }),
            Some(other) => Err(format!(
                "{at}.law must be \"log-normal\" or \"rosin-rammler\", got {other}"
            )),
            None => Err(format!("{at}.law is missing")),
        }
    }

    /// The parameter keys of the law.
    pub fn keys(&self) -> [&'static str; 2] {
        match self {
            Self::LogNormal { .. } => ["median", "sigma"],
            Self::RosinRammler { .. } => ["d63", "n"],
        }
    }

    pub fn write(&self, o: &mut Map<String, Value>) {
        match *self {
            Self::LogNormal { median, sigma } => {
                o.insert("law".into(), json!("log-normal"));
                o.insert("median".into(), json!(median));
                o.insert("sigma".into(), json!(sigma));
            }
            Self::RosinRammler { d63, n } => {
                o.insert("law".into(), json!("rosin-rammler"));
                o.insert("d63".into(), json!(d63));
                o.insert("n".into(), json!(n));
            }
        }
    }

    /// `F(d)`.
    pub fn cdf(&self, d: f64) -> f64 {
        match *self {
            Self::LogNormal { median, sigma } => {
                0.5 * (1.0 + erf((d / median).ln() / (sigma * std::f64::consts::SQRT_2)))
            }
            Self::RosinRammler { d63, n } => 1.0 - (-(d / d63).powf(n)).exp(),
        }
    }

    /// The classes over `[min, max]`: `(size, weight)`, weights summing to 1; an error when
    /// the law leaves no weight there.
    pub fn classes(&self, min: f64, max: f64, bins: usize) -> Result<Vec<(f64, f64)>, String> {
        let (l0, l1) = (min.ln(), max.ln());
        let edge = |i: usize| (l0 + (l1 - l0) * i as f64 / bins as f64).exp();
        let total = self.cdf(max) - self.cdf(min);
        if total.is_nan() || total <= 1e-12 {
            return Err(format!(
                "sizes: the law puts no weight between min {min} and max {max} ({total:e})"
            ));
        }
        Ok((0..bins)
            .map(|i| {
                let (lo, hi) = (edge(i), edge(i + 1));
                ((lo * hi).sqrt(), (self.cdf(hi) - self.cdf(lo)) / total)
            })
            .collect())
    }

    /// One line saying how the law was cut, for the result.
    pub fn describe(&self, min: f64, max: f64, bins: usize, unit: &str) -> String {
        let law = match *self {
            Self::LogNormal { median, sigma } => {
                format!("log-normal (median {median} {unit}, sigma of ln d {sigma})")
            }
            Self::RosinRammler { d63, n } => format!("Rosin-Rammler (d63 {d63} {unit}, n {n})"),
        };
        format!(
            "{law} truncated to [{min}, {max}] {unit}, cut into {bins} classes equal in ln d, each at its interval's geometric midpoint with the law's share of the interval"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_classes_carry_the_laws_share_of_each_interval() {
        // Log-normal median 1, sigma 0.5 over [e^-1, e^1] in two bins: the halves of a
        // symmetric interval about the median, 0.5 each; the midpoints e^-0.5 and e^0.5.
        let law = Law::LogNormal {
            median: 1.0,
            sigma: 0.5,
        };
        let c = law.classes((-1.0f64).exp(), 1.0f64.exp(), 2).unwrap();
        assert!((c[0].1 - 0.5).abs() < 1e-12 && (c[1].1 - 0.5).abs() < 1e-12);
        assert!((c[0].0 - (-0.5f64).exp()).abs() < 1e-12);
        // Rosin–Rammler: F(d63) = 1 - 1/e whatever n.
        let rr = Law::RosinRammler { d63: 2.0, n: 3.0 };
        assert!((rr.cdf(2.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        let c = rr.classes(0.5, 4.0, 6).unwrap();
        assert!((c.iter().map(|x| x.1).sum::<f64>() - 1.0).abs() < 1e-12);
        // Far in the tail there is nothing to cut.
        let far = law.classes(1e3, 1e4, 3).unwrap_err();
        assert!(far.contains("no weight"), "{far}");
    }
}
