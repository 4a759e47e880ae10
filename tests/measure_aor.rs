//! Outer surface, AOR fits and the JGS method on synthetic states with known answers.

mod common;

use aor_campaign::measure::snapshot::Body;
use aor_campaign::measure::{
    MeasureError, Window, jgs_angle_deg, linear_fit, outer_surface, quadratic_fit, scan_x_max,
};
use common::*;
use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

const ALL: Window = Window {
    x_min: f64::NEG_INFINITY,
    x_max: f64::INFINITY,
};

fn profile(pts: &[aor_campaign::measure::SurfacePoint]) -> Vec<(f64, f64)> {
    pts.iter().map(|p| (p.x_tilde, p.y_tilde)).collect()
}

/// A plane-strain heap whose surface spheres lie exactly on `z = b + tan(alpha) x~`, with
/// two buried spheres under each surface sphere (which must not be picked).
fn planar_heap(alpha_deg: f64, b: f64) -> Vec<Body> {
    let (l, n) = (0.10, 9); // N_x = N_y = round(0.1 / 0.01) - 1 = 9
    let mut bodies = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = (i as f64 + 0.5) * l / n as f64;
            let y = (j as f64 + 0.5) * l / n as f64;
            let z = b + alpha_deg.to_radians().tan() * (l - x);
            for dz in [0.0, 0.004, 0.011] {
                bodies.push(sphere_body(bodies.len(), Point3::new(x, y, z - dz), R_S));
            }
        }
    }
    bodies
}

#[test]
fn plane_of_known_slope_gives_its_angle_and_zero_std() {
    // Exact data: the fit must return the angle to rounding (1e-9 degrees) and StD = 0 to
    // rounding; 81 cells of the 9 x 9 grid, one surface point each.
    let snap = snapshot(plane_strain(), planar_heap(33.0, 0.02));
    let surface = outer_surface(&snap);
    assert_eq!(surface.len(), 81);
    assert!(
        surface
            .iter()
            .all(|p| (p.y_tilde - (0.02 + 33f64.to_radians().tan() * p.x_tilde)).abs() < 1e-12)
    );
    let fit = linear_fit(&profile(&surface), ALL).unwrap();
    assert!((fit.alpha_deg - 33.0).abs() < 1e-9, "{fit:?}");
    assert!(fit.std_alpha_deg < 1e-9 && fit.std_a1 < 1e-9, "{fit:?}");
    assert!((fit.b1 - 0.02).abs() < 1e-12);
}

#[test]
fn cone_of_known_slope_gives_its_angle() {
    // Axisymmetric: surface spheres on z = b + tan(alpha) (R - r), one per (theta, z) cell
    // of the study's grid (N_theta = round(2 pi 0.08 / 0.01) - 1 = 49, N_z = round(9) - 1 =
    // 8, cells 1..=4 in z), each with a buried sphere 5 mm further in. The grid keeps the
    // outermost; the angle is exact to rounding (1e-9 degrees).
    let (r_cyl, alpha, b) = (0.08, 28.0f64.to_radians(), 0.012);
    let mut bodies = Vec::new();
    for t in 0..49 {
        let theta = 2.0 * PI * (t as f64 + 0.5) / 49.0;
        for k in 1..=4 {
            let z = (k as f64 + 0.5) * 0.09 / 8.0;
            let r = r_cyl - (z - b) / alpha.tan();
            for dr in [0.0, 0.005] {
                let c = Point3::new((r - dr) * theta.cos(), (r - dr) * theta.sin(), z);
                bodies.push(sphere_body(bodies.len(), c, R_S));
            }
        }
    }
    let surface = outer_surface(&snapshot(axisymmetric(), bodies));
    assert_eq!(surface.len(), 49 * 4);
    let fit = linear_fit(&profile(&surface), ALL).unwrap();
    assert!(
        (fit.alpha_deg - 28.0).abs() < 1e-9 && fit.std_alpha_deg < 1e-9,
        "{fit:?}"
    );
}

#[test]
fn noisy_points_give_the_analytic_standard_error() {
    // y = a x + b + N(0, s^2) on 40 fixed abscissae, 4000 noise seeds. The true standard
    // error of the slope is s / sqrt(Sxx). Checks, with tolerances from the sampling error
    // of 4000 repetitions:
    // * the spread of the fitted a1 over seeds matches it: the relative standard error of
    //   a sample standard deviation is 1/sqrt(2 * 4000) = 1.1 %, tolerance 5 %;
    // * the mean of the reported StD(a1)^2 (unbiased for s^2/Sxx) matches it: relative
    //   standard error sqrt(2/38)/sqrt(4000) = 0.36 %, tolerance 2 %;
    // * the spread of alpha matches the reported StD(alpha) (delta method, small noise):
    //   tolerance 5 %.
    let (a, b, s) = (0.6, 0.01, 0.002);
    let xs: Vec<f64> = (0..40).map(|i| 0.004 + 0.0024 * i as f64).collect();
    let mean_x = xs.iter().sum::<f64>() / 40.0;
    let sxx: f64 = xs.iter().map(|x| (x - mean_x).powi(2)).sum();
    let true_std = s / sxx.sqrt();
    let noise = Normal::new(0.0, s).unwrap();
    let (mut slopes, mut alphas, mut var_sum, mut alpha_std_sum) = (vec![], vec![], 0.0, 0.0);
    let seeds = 4000;
    for seed in 0..seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pts: Vec<(f64, f64)> = xs
            .iter()
            .map(|&x| (x, a * x + b + noise.sample(&mut rng)))
            .collect();
        let fit = linear_fit(&pts, ALL).unwrap();
        slopes.push(fit.a1);
        alphas.push(fit.alpha_deg);
        var_sum += fit.std_a1.powi(2);
        alpha_std_sum += fit.std_alpha_deg;
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let n = seeds as f64;
    assert!(
        (sd(&slopes) / true_std - 1.0).abs() < 0.05,
        "{} vs {true_std}",
        sd(&slopes)
    );
    assert!(((var_sum / n).sqrt() / true_std - 1.0).abs() < 0.01 * 2.0);
    assert!((sd(&alphas) / (alpha_std_sum / n) - 1.0).abs() < 0.05);
}

#[test]
fn parabola_gives_its_local_angles() {
    // Exact points on y = a2 x^2 + b2 x + c2: the coefficients come back to 1e-9 relative
    // and the local angle atan(2 a2 x + b2) to 1e-7 degrees.
    let (a2, b2, c2) = (-8.0, 0.9, 0.015);
    let pts: Vec<(f64, f64)> = (0..30)
        .map(|i| 0.003 + 0.003 * i as f64)
        .map(|x| (x, a2 * x * x + b2 * x + c2))
        .collect();
    let q = quadratic_fit(&pts, ALL).unwrap();
    assert!(
        (q.a2 / a2 - 1.0).abs() < 1e-9
            && (q.b2 / b2 - 1.0).abs() < 1e-9
            && (q.c2 / c2 - 1.0).abs() < 1e-9
    );
    for x in [0.0, 0.02, 0.05, 0.09] {
        let expected = (2.0 * a2 * x + b2).atan().to_degrees();
        assert!((q.local_angle_deg(x) - expected).abs() < 1e-7);
    }
    // At the vertex x = -b2 / (2 a2) the slope is zero.
    assert!(q.local_angle_deg(-b2 / (2.0 * a2)).abs() < 1e-7);
}

#[test]
fn window_and_scan_follow_x_max() {
    // A heap with two slopes: 20 degrees for x~ < 0.05, 40 beyond. The scan must give 20
    // (exactly, to 1e-9) while x~_max <= 0.05 and a larger angle past it; windows with fewer
    // than 3 points are errors, not angles.
    let t20 = 20f64.to_radians().tan();
    let t40 = 40f64.to_radians().tan();
    let pts: Vec<(f64, f64)> = (0..50)
        .map(|i| 0.001 + 0.002 * i as f64)
        .map(|x| {
            (
                x,
                if x < 0.05 {
                    t20 * x
                } else {
                    t20 * 0.05 + t40 * (x - 0.05)
                },
            )
        })
        .collect();
    let scan = scan_x_max(&pts, 0.0032, 0.10, &[0.02, 0.3, 0.5, 0.8, 1.0]);
    assert!(
        scan[0].aor_deg.is_none() && scan[0].error.as_deref().unwrap().contains("too few points")
    );
    assert!((scan[1].aor_deg.unwrap() - 20.0).abs() < 1e-9);
    assert!((scan[2].aor_deg.unwrap() - 20.0).abs() < 1e-9);
    assert!(scan[3].aor_deg.unwrap() > 25.0 && scan[3].aor_std_deg.unwrap() > 0.1);
    assert!(scan[4].aor_deg.unwrap() > scan[3].aor_deg.unwrap());
    let e = linear_fit(
        &pts,
        Window {
            x_min: 0.5,
            x_max: 0.6,
        },
    )
    .unwrap_err();
    assert!(matches!(e, MeasureError::TooFewPoints { found: 0, .. }));
}

#[test]
fn jgs_plane_strain_uses_the_top_of_the_highest_grain() {
    // Highest sphere centre (0.03, 0.05, 0.08), radius R_S: apex z = 0.08 + R_S; ridge top
    // at (0.10, 0.005). The angle is exact to 1e-9 degrees.
    let bodies = vec![
        sphere_body(0, Point3::new(0.03, 0.05, 0.08), R_S),
        sphere_body(1, Point3::new(0.08, 0.02, 0.02), R_S),
    ];
    let got = jgs_angle_deg(&snapshot(plane_strain(), bodies), 360).unwrap();
    let expected = (0.08 + R_S - 0.005).atan2(0.10 - 0.03).to_degrees();
    assert!((got - expected).abs() < 1e-9, "{got} vs {expected}");
}

#[test]
fn jgs_axisymmetric_averages_over_the_rim() {
    // Apex on the axis: every direction gives atan((z - h_rim) / R) exactly.
    let top = 0.05;
    let on_axis = vec![sphere_body(0, Point3::new(0.0, 0.0, top - R_S), R_S)];
    let got = jgs_angle_deg(&snapshot(axisymmetric(), on_axis), 360).unwrap();
    let expected = (top - 0.01f64).atan2(0.08).to_degrees();
    assert!((got - expected).abs() < 1e-9);
    // Apex 2 cm off the axis: the 360-direction mean of a smooth periodic function equals
    // the azimuthal integral (here by a 100k-point rule) to far below 1e-6 degrees; it
    // differs from the on-axis angle.
    let off = vec![sphere_body(0, Point3::new(0.02, 0.0, top - R_S), R_S)];
    let got = jgs_angle_deg(&snapshot(axisymmetric(), off), 360).unwrap();
    let m = 100_000;
    let integral = (0..m)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / m as f64;
            (top - 0.01f64).atan2((0.02 - 0.08 * phi.cos()).hypot(0.08 * phi.sin()))
        })
        .sum::<f64>()
        / m as f64;
    assert!(
        (got - integral.to_degrees()).abs() < 1e-6,
        "{got} vs {}",
        integral.to_degrees()
    );
    assert!((got - expected).abs() > 0.1);
}
