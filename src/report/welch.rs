//! Difference of two means with its standard error and Welch's t-test (unequal variances,
//! Welch–Satterthwaite degrees of freedom): is a speed-up free?

use super::stats::Summary;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Welch {
    /// `mean_a - mean_b`.
    pub diff: f64,
    /// `sqrt(s_a^2 / n_a + s_b^2 / n_b)`.
    pub se: f64,
    pub t: f64,
    pub dof: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// `None` when a side has fewer than 2 values, or both have no spread.
pub fn welch(a: &Summary, b: &Summary) -> Option<Welch> {
    let (sa, sb) = (a.std?, b.std?);
    let (va, vb) = (sa * sa / a.n as f64, sb * sb / b.n as f64);
    let se = (va + vb).sqrt();
    if se <= 0.0 || !se.is_finite() {
        return None;
    }
    let diff = a.mean - b.mean;
    let t = diff / se;
    let dof = (va + vb).powi(2) / (va * va / (a.n as f64 - 1.0) + vb * vb / (b.n as f64 - 1.0));
    let dist = StudentsT::new(0.0, 1.0, dof).ok()?;
    let p = (2.0 * dist.cdf(-t.abs())).min(1.0);
    Some(Welch {
        diff,
        se,
        t,
        dof,
        p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::stats::summarize;

    #[test]
    fn matches_a_hand_computation() {
        // a: mean 20, s^2 = 10/4 = 2.5; b: mean 22, s^2 = 2/2 = 1.
        let a = summarize(&[18.0, 19.0, 20.0, 21.0, 22.0]).unwrap();
        let b = summarize(&[21.0, 22.0, 23.0]).unwrap();
        let w = welch(&a, &b).unwrap();
        let (va, vb): (f64, f64) = (2.5 / 5.0, 1.0 / 3.0);
        assert!((w.diff + 2.0).abs() < 1e-12);
        assert!((w.se - (va + vb).sqrt()).abs() < 1e-12);
        let dof = (va + vb).powi(2) / (va * va / 4.0 + vb * vb / 2.0);
        assert!((w.dof - dof).abs() < 1e-12);
        // t = -2 / sqrt(5/6) = -2.19089, dof = 100/17 = 5.88235; two-sided p = 0.071887 by
        // Simpson's rule on the t density (200,000 intervals), computed apart.
        assert!((w.t + 2.190890).abs() < 1e-5, "{w:?}");
        assert!((w.dof - 100.0 / 17.0).abs() < 1e-9, "{w:?}");
        assert!((w.p - 0.071887).abs() < 2e-5, "{w:?}");
        assert!(welch(&summarize(&[1.0]).unwrap(), &b).is_none());
    }
}
