//! Angle-of-repose fits on the projected outer surface (docs/physics.md#angle-of-repose).

use super::error::MeasureError;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The linear fit `y~ = a1 x~ + b1` and the angle with its standard error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LinearFit {
    pub a1: f64,
    pub b1: f64,
    /// Standard error of the slope.
    pub std_a1: f64,
    /// `atan(a1)`, degrees.
    pub alpha_deg: f64,
    /// `StD(a1) / (1 + a1^2)`, converted to degrees.
    pub std_alpha_deg: f64,
    pub n_points: usize,
}

/// The second-degree fit `y~ = a2 x~^2 + b2 x~ + c2`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct QuadraticFit {
    pub a2: f64,
    pub b2: f64,
    pub c2: f64,
}

impl QuadraticFit {
    /// The local angle `atan(2 a2 x~ + b2)`, degrees.
    pub fn local_angle_deg(&self, x_tilde: f64) -> f64 {
        (2.0 * self.a2 * x_tilde + self.b2).atan().to_degrees()
    }
}

/// The fit window `[x~_min, x~_max]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Window {
    pub x_min: f64,
    pub x_max: f64,
}

impl Window {
    /// The points `(x~, y~)` with `x~` in the window (bounds included).
    pub fn select(&self, points: &[(f64, f64)]) -> Vec<(f64, f64)> {
        points
            .iter()
            .copied()
            .filter(|(x, _)| (self.x_min..=self.x_max).contains(x))
            .collect()
    }
}

/// How many clearly distinct abscissae the points have (relative tolerance 1e-12 of the span).
fn distinct_abscissae(points: &[(f64, f64)]) -> usize {
    let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    let span = xs.last().unwrap_or(&0.0) - xs.first().unwrap_or(&0.0);
    let tol = 1e-12 * span.abs().max(f64::MIN_POSITIVE);
    xs.windows(2).filter(|w| w[1] - w[0] > tol).count() + usize::from(!xs.is_empty())
}

fn check_count(fit: &'static str, pts: &[(f64, f64)], window: Window) -> Result<(), MeasureError> {
    if pts.len() < 3 {
        return Err(MeasureError::TooFewPoints {
            fit,
            found: pts.len(),
            needed: 3,
            x_min: window.x_min,
            x_max: window.x_max,
        });
    }
    Ok(())
}

/// Least-squares line through the points of the window, with `StD(a1)` and `StD(alpha)`.
pub fn linear_fit(points: &[(f64, f64)], window: Window) -> Result<LinearFit, MeasureError> {
    let pts = window.select(points);
    check_count("linear", &pts, window)?;
    if distinct_abscissae(&pts) < 2 {
        return Err(MeasureError::DegenerateFit {
            fit: "linear",
            reason: format!("all {} points share one x~", pts.len()),
        });
    }
    let n = pts.len() as f64;
    let mean_x = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let a1 = sxy / sxx;
    let b1 = mean_y - a1 * mean_x;
    let sse: f64 = pts.iter().map(|p| (a1 * p.0 + b1 - p.1).powi(2)).sum();
    let std_a1 = (sse / (n - 2.0) / sxx).sqrt();
    Ok(LinearFit {
        a1,
        b1,
        std_a1,
        alpha_deg: a1.atan().to_degrees(),
        std_alpha_deg: (std_a1 / (1.0 + a1 * a1)).to_degrees(),
        n_points: pts.len(),
    })
}

/// Least-squares parabola through the points of the window. The abscissae are centred and
/// scaled before solving the normal equations, so the 3x3 system stays well conditioned.
pub fn quadratic_fit(points: &[(f64, f64)], window: Window) -> Result<QuadraticFit, MeasureError> {
    let pts = window.select(points);
    check_count("quadratic", &pts, window)?;
    if distinct_abscissae(&pts) < 3 {
        return Err(MeasureError::DegenerateFit {
            fit: "quadratic",
            reason: format!("the {} points have fewer than 3 distinct x~", pts.len()),
        });
    }
    let n = pts.len() as f64;
    let m = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let s = (pts.iter().map(|p| (p.0 - m).powi(2)).sum::<f64>() / n).sqrt();
    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for &(x, y) in &pts {
        let u = (x - m) / s;
        let row = Vector3::new(u * u, u, 1.0);
        normal += row * row.transpose();
        rhs += row * y;
    }
    let coef =
        normal
            .cholesky()
            .map(|c| c.solve(&rhs))
            .ok_or_else(|| MeasureError::DegenerateFit {
                fit: "quadratic",
                reason: "singular normal equations".into(),
            })?;
    // Back from u = (x - m)/s: y = A u^2 + B u + C.
    let (a, b, c) = (coef[0], coef[1], coef[2]);
    Ok(QuadraticFit {
        a2: a / (s * s),
        b2: b / s - 2.0 * a * m / (s * s),
        c2: a * m * m / (s * s) - b * m / s + c,
    })
}

/// One window of the `x~_max` scan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ScanEntry {
    pub x_max_frac: f64,
    pub x_max: f64,
    pub aor_deg: Option<f64>,
    pub aor_std_deg: Option<f64>,
    pub n_points: usize,
    pub error: Option<String>,
}

/// The angle and its StD for each `x~_max = frac * x~_box`, `x~_min` fixed.
pub fn scan_x_max(
    points: &[(f64, f64)],
    x_min: f64,
    x_box: f64,
    fractions: &[f64],
) -> Vec<ScanEntry> {
    fractions
        .iter()
        .map(|&frac| {
            let window = Window {
                x_min,
                x_max: frac * x_box,
            };
            let fit = linear_fit(points, window);
            ScanEntry {
                x_max_frac: frac,
                x_max: window.x_max,
                aor_deg: fit.as_ref().ok().map(|f| f.alpha_deg),
                aor_std_deg: fit.as_ref().ok().map(|f| f.std_alpha_deg),
                n_points: window.select(points).len(),
                error: fit.err().map(|e| e.to_string()),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Window = Window {
        x_min: f64::NEG_INFINITY,
        x_max: f64::INFINITY,
    };

    #[test]
    fn two_points_are_too_few() {
        let err = linear_fit(&[(0.0, 0.0), (1.0, 1.0)], ALL).unwrap_err();
        assert!(
            matches!(err, MeasureError::TooFewPoints { found: 2, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("too few points"));
    }

    #[test]
    fn one_abscissa_is_degenerate() {
        let pts = [(1.0, 0.0), (1.0, 1.0), (1.0, 2.0)];
        assert!(matches!(
            linear_fit(&pts, ALL),
            Err(MeasureError::DegenerateFit { .. })
        ));
        assert!(matches!(
            quadratic_fit(&pts, ALL),
            Err(MeasureError::DegenerateFit { .. })
        ));
        let two = [(0.0, 0.0), (1.0, 1.0), (1.0, 2.0), (0.0, 1.0)];
        assert!(matches!(
            quadratic_fit(&two, ALL),
            Err(MeasureError::DegenerateFit { .. })
        ));
    }

    #[test]
    fn window_bounds_are_inclusive() {
        let w = Window {
            x_min: 1.0,
            x_max: 2.0,
        };
        assert_eq!(
            w.select(&[(0.5, 0.0), (1.0, 0.0), (2.0, 0.0), (2.5, 0.0)])
                .len(),
            2
        );
    }
}
