//! Ordinary least squares of a run metric on named predictors with an intercept, and the
//! leave-one-group-out error: how well the fit predicts a grain it has not seen, which
//! the R² over runs does not say when several runs share each grain's predictors.
//!
//! The design is solved on centred, unit-norm predictors (well conditioned whatever their
//! units) and mapped back; standard errors from `s² (XᵀX)⁻¹`, intervals by Student's t
//! with `n − p − 1` degrees of freedom.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A predictor whose spread is below this share of its size is constant: shape indices
/// come out of numerical searches (the minimal box, the hull) good to about 1e-12, so a
/// grain set whose flatness differs by that much has one flatness.
const CONSTANT: f64 = 1e-9;
/// A unit-norm centred predictor whose part outside the others' span is below this is
/// collinear with them.
const COLLINEAR: f64 = 1e-9;

/// One coefficient with its standard error and 95 % interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Coefficient {
    /// `intercept` or the predictor's name.
    pub name: String,
    pub estimate: f64,
    pub se: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Regression {
    /// The intercept first, then the predictors in the order given.
    pub coefficients: Vec<Coefficient>,
    /// Rows fitted, and the residual degrees of freedom `n − p − 1`.
    pub n: usize,
    pub dof: usize,
    pub r2: f64,
    pub adj_r2: f64,
    /// `sqrt(RSS / (n − p − 1))`.
    pub residual_std: f64,
}

impl Regression {
    /// The fitted value at predictor values `x` (in the predictors' order).
    pub fn predict(&self, x: &[f64]) -> f64 {
        predict(
            &self
                .coefficients
                .iter()
                .map(|c| c.estimate)
                .collect::<Vec<_>>(),
            x,
        )
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RegressionError {
    #[error("a regression needs at least one predictor")]
    NoPredictors,
    #[error("{name} is not a finite number in row {row}")]
    NotFinite { name: String, row: usize },
    #[error(
        "too few runs: {rows} for {predictors} predictors and an intercept (at least {needed})"
    )]
    TooFewRows {
        rows: usize,
        predictors: usize,
        needed: usize,
    },
    #[error("the predictor {0} is constant over the runs")]
    Constant(String),
    #[error("the response is constant over the runs: R² has no meaning")]
    ConstantResponse,
    #[error(
        "the design is rank-deficient: {} are collinear (with the intercept); {distinct_rows} distinct rows of predictors for {coefficients} coefficients",
        predictors.join(", ")
    )]
    Collinear {
        predictors: Vec<String>,
        distinct_rows: usize,
        coefficients: usize,
    },
    #[error("leaving one group out needs at least 2 groups, got {0}")]
    TooFewGroups(usize),
}

/// Fits `y = b0 + Σ b_j x_j` over rows `x[i]` (one value per name). Refuses too few rows
/// for one residual degree of freedom, a constant predictor or response, and collinear
/// predictors (named).
pub fn ols(names: &[String], x: &[Vec<f64>], y: &[f64]) -> Result<Regression, RegressionError> {
    let p = names.len();
    if p > 0 && y.len() < p + 2 {
        return Err(RegressionError::TooFewRows {
            rows: y.len(),
            predictors: p,
            needed: p + 2,
        });
    }
    let e = estimate(names, x, y)?;
    let (n, dof) = (y.len(), y.len() - p - 1);
    let mean = y.iter().sum::<f64>() / n as f64;
    let tss: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    if y.iter()
        .all(|v| (v - mean).abs() <= CONSTANT * mean.abs().max(1.0))
    {
        return Err(RegressionError::ConstantResponse);
    }
    let rss: f64 = x
        .iter()
        .zip(y)
        .map(|(row, v)| (v - predict(&e.beta, row)).powi(2))
        .sum();
    let s2 = rss / dof as f64;
    let t = StudentsT::new(0.0, 1.0, dof as f64)
        .expect("one degree of freedom at least")
        .inverse_cdf(0.975);
    let coefficients = std::iter::once("intercept".to_string())
        .chain(names.iter().cloned())
        .enumerate()
        .map(|(j, name)| {
            let se = (s2 * e.cov[(j, j)]).max(0.0).sqrt();
            Coefficient {
                name,
                estimate: e.beta[j],
                se,
                lo: e.beta[j] - t * se,
                hi: e.beta[j] + t * se,
            }
        })
        .collect();
    let r2 = 1.0 - rss / tss;
    Ok(Regression {
        coefficients,
        n,
        dof,
        r2,
        adj_r2: 1.0 - (1.0 - r2) * (n - 1) as f64 / dof as f64,
        residual_std: s2.sqrt(),
    })
}

/// One group's out-of-sample error: the fit without its rows at its mean predictors,
/// against its mean response (`error = predicted − observed`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupError {
    pub group: String,
    pub rows: usize,
    pub observed: f64,
    pub predicted: Option<f64>,
    pub error: Option<f64>,
    /// Why the fit without this group was refused.
    pub refused: Option<String>,
}

/// Leave-one-group-out errors, in the groups' order of first row, and their RMS over the
/// groups that could be predicted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Logo {
    pub groups: Vec<GroupError>,
    pub rms: Option<f64>,
}

/// For each group (`groups[i]` names row `i`'s), refits on the other rows (needing only a
/// full-rank design, not a residual degree of freedom) and predicts the group's mean.
pub fn leave_one_group_out(
    names: &[String],
    x: &[Vec<f64>],
    y: &[f64],
    groups: &[String],
) -> Result<Logo, RegressionError> {
    assert_eq!(groups.len(), y.len(), "one group per row");
    let mut order: Vec<&str> = Vec::new();
    for g in groups {
        if !order.contains(&g.as_str()) {
            order.push(g);
        }
    }
    if order.len() < 2 {
        return Err(RegressionError::TooFewGroups(order.len()));
    }
    let mut out = Vec::new();
    for g in order {
        let (mut xi, mut yi, mut xo, mut yo) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for ((row, v), k) in x.iter().zip(y).zip(groups) {
            if k == g {
                xo.push(row.clone());
                yo.push(*v);
            } else {
                xi.push(row.clone());
                yi.push(*v);
            }
        }
        let m = yo.len() as f64;
        let observed = yo.iter().sum::<f64>() / m;
        let at: Vec<f64> = (0..names.len())
            .map(|j| xo.iter().map(|r| r[j]).sum::<f64>() / m)
            .collect();
        let fit = estimate(names, &xi, &yi);
        let predicted = fit.as_ref().ok().map(|e| predict(&e.beta, &at));
        out.push(GroupError {
            group: g.to_string(),
            rows: yo.len(),
            observed,
            predicted,
            error: predicted.map(|p| p - observed),
            refused: fit.err().map(|e| e.to_string()),
        });
    }
    let errors: Vec<f64> = out.iter().filter_map(|g| g.error).collect();
    let rms = (!errors.is_empty())
        .then(|| (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt());
    Ok(Logo { groups: out, rms })
}

fn predict(beta: &[f64], x: &[f64]) -> f64 {
    beta[0] + beta[1..].iter().zip(x).map(|(b, v)| b * v).sum::<f64>()
}

/// Coefficients (intercept first) and `(XᵀX)⁻¹` in the original units.
struct Estimate {
    beta: Vec<f64>,
    cov: DMatrix<f64>,
}

/// The least-squares coefficients of a full-rank design with at least `p + 1` rows.
fn estimate(names: &[String], x: &[Vec<f64>], y: &[f64]) -> Result<Estimate, RegressionError> {
    let (n, p) = (y.len(), names.len());
    if p == 0 {
        return Err(RegressionError::NoPredictors);
    }
    assert!(
        x.len() == n && x.iter().all(|r| r.len() == p),
        "one value per predictor and row"
    );
    for (i, (row, v)) in x.iter().zip(y).enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(RegressionError::NotFinite {
                name: names[j].clone(),
                row: i,
            });
        }
        if !v.is_finite() {
            return Err(RegressionError::NotFinite {
                name: "the response".into(),
                row: i,
            });
        }
    }
    if n < p + 1 {
        return Err(RegressionError::TooFewRows {
            rows: n,
            predictors: p,
            needed: p + 1,
        });
    }
    let Scaled { z, centre, norm } = scaled(names, x)?;
    check_rank(names, x, &z)?;
    let mut xs = DMatrix::from_element(n, p + 1, 1.0);
    xs.view_mut((0, 1), (n, p)).copy_from(&z);
    let qr = xs.qr();
    let r = qr.r();
    let qty = qr.q().transpose() * DVector::from_column_slice(y);
    let bs = r.solve_upper_triangular(&qty).expect("a full-rank design");
    let rinv = r.try_inverse().expect("a full-rank design");
    let cov_s = &rinv * rinv.transpose();
    // b_j = bs_j / norm_j; b_0 = bs_0 − Σ bs_j centre_j / norm_j.
    let mut t = DMatrix::identity(p + 1, p + 1);
    for (j, (c, l)) in centre.iter().zip(&norm).enumerate() {
        t[(j + 1, j + 1)] = 1.0 / l;
        t[(0, j + 1)] = -c / l;
    }
    let beta = (&t * bs).iter().copied().collect();
    Ok(Estimate {
        beta,
        cov: &t * cov_s * t.transpose(),
    })
}

/// The predictors centred and scaled to unit norm (the columns of `z`), with their means
/// and norms.
struct Scaled {
    z: DMatrix<f64>,
    centre: Vec<f64>,
    norm: Vec<f64>,
}

/// The design's predictors as [`Scaled`]; a constant one is refused by name.
fn scaled(names: &[String], x: &[Vec<f64>]) -> Result<Scaled, RegressionError> {
    let n = x.len();
    let mut z = DMatrix::zeros(n, names.len());
    let (mut centre, mut norm) = (Vec::new(), Vec::new());
    for (j, name) in names.iter().enumerate() {
        let mean = x.iter().map(|r| r[j]).sum::<f64>() / n as f64;
        let column: Vec<f64> = x.iter().map(|r| r[j]).collect();
        if !varies(&column) {
            return Err(RegressionError::Constant(name.clone()));
        }
        let len = x.iter().map(|r| (r[j] - mean).powi(2)).sum::<f64>().sqrt();
        for (i, r) in x.iter().enumerate() {
            z[(i, j)] = (r[j] - mean) / len;
        }
        centre.push(mean);
        norm.push(len);
    }
    Ok(Scaled { z, centre, norm })
}

/// Whether the values are not all the same, to [`CONSTANT`] of their size.
pub fn varies(v: &[f64]) -> bool {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    hi - lo > CONSTANT * lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE)
}

/// Each centred predictor against the span of those before it: the first that lies in
/// it is refused with the predictors it is a combination of.
fn check_rank(names: &[String], x: &[Vec<f64>], z: &DMatrix<f64>) -> Result<(), RegressionError> {
    for j in 1..z.ncols() {
        let before = z.columns(0, j).into_owned();
        let col = z.column(j).into_owned();
        let svd = before.clone().svd(true, true);
        let coef = svd.solve(&col, 1e-12).expect("U and V asked for");
        let rest = (&col - &before * &coef).norm();
        if rest < COLLINEAR {
            let mut predictors: Vec<String> = (0..j)
                .filter(|&k| coef[k].abs() > 1e-6)
                .map(|k| names[k].clone())
                .collect();
            predictors.push(names[j].clone());
            let mut distinct: Vec<&Vec<f64>> = Vec::new();
            for r in x {
                if !distinct.contains(&r) {
                    distinct.push(r);
                }
            }
            return Err(RegressionError::Collinear {
                predictors,
                distinct_rows: distinct.len(),
                coefficients: names.len() + 1,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
