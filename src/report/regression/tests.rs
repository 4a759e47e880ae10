use super::*;

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|s| s.to_string()).collect()
}

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} against {b} (tolerance {tol})");
}

#[test]
fn an_exact_plane_gives_its_coefficients_r2_one_and_no_out_of_group_error() {
    // y = 2 + 3 x1 − x2 on a grid with four groups of three rows, no noise.
    let mut x = Vec::new();
    let mut groups = Vec::new();
    for (g, (a, b)) in [(0.0, 1.0), (1.0, 0.5), (2.0, 3.0), (4.0, 2.0)]
        .iter()
        .enumerate()
    {
        for k in 0..3 {
            x.push(vec![
                a + 0.1 * k as f64,
                b - 0.2 * k as f64 + 0.05 * (g * k) as f64,
            ]);
            groups.push(format!("g{g}"));
        }
    }
    let y: Vec<f64> = x.iter().map(|r| 2.0 + 3.0 * r[0] - r[1]).collect();
    let n = names(&["x1", "x2"]);
    let f = ols(&n, &x, &y).unwrap();
    let want = [("intercept", 2.0), ("x1", 3.0), ("x2", -1.0)];
    for (c, (name, v)) in f.coefficients.iter().zip(want) {
        assert_eq!(c.name, name);
        close(c.estimate, v, 1e-12);
        close(c.se, 0.0, 1e-12);
        close(c.lo, v, 1e-11);
        close(c.hi, v, 1e-11);
    }
    assert_eq!((f.n, f.dof), (12, 9));
    close(f.r2, 1.0, 1e-14);
    close(f.adj_r2, 1.0, 1e-14);
    close(f.residual_std, 0.0, 1e-13);
    close(f.predict(&[1.0, 1.0]), 4.0, 1e-12);
    let logo = leave_one_group_out(&n, &x, &y, &groups).unwrap();
    assert_eq!(logo.groups.len(), 4);
    for g in &logo.groups {
        assert_eq!(g.rows, 3);
        close(g.error.unwrap(), 0.0, 1e-11);
    }
    close(logo.rms.unwrap(), 0.0, 1e-11);
}

/// Student's t quantiles t(0.975; dof) from the tables.
const T975_3: f64 = 3.182_446_305_284_263;
const T975_5: f64 = 2.570_581_835_636_314;

#[test]
fn a_straight_line_matches_the_hand_computation() {
    // x = 1..5, y = 1, 3, 2, 5, 4: Sxx = 10, Sxy = 8, b = 0.8, a = 0.6, RSS = 3.6,
    // TSS = 10, s² = 1.2, se(b) = sqrt(1.2 / 10), se(a) = sqrt(1.2 (1/5 + 9/10)).
    let x: Vec<Vec<f64>> = (1..=5).map(|v| vec![f64::from(v)]).collect();
    let y = [1.0, 3.0, 2.0, 5.0, 4.0];
    let f = ols(&names(&["x"]), &x, &y).unwrap();
    let (a, b) = (&f.coefficients[0], &f.coefficients[1]);
    close(a.estimate, 0.6, 1e-12);
    close(b.estimate, 0.8, 1e-12);
    close(b.se, 0.12f64.sqrt(), 1e-12);
    close(a.se, 1.32f64.sqrt(), 1e-12);
    close(b.lo, 0.8 - T975_3 * 0.12f64.sqrt(), 1e-9);
    close(b.hi, 0.8 + T975_3 * 0.12f64.sqrt(), 1e-9);
    close(a.lo, 0.6 - T975_3 * 1.32f64.sqrt(), 1e-9);
    close(f.r2, 0.64, 1e-12);
    close(f.adj_r2, 1.0 - 0.36 * 4.0 / 3.0, 1e-12);
    close(f.residual_std, 1.2f64.sqrt(), 1e-12);
}

#[test]
fn a_replicated_two_level_factorial_matches_the_hand_computation() {
    // An orthogonal design: XᵀX = 8 I, so b = Xᵀy / 8 and every se = s / sqrt(8).
    // y = 1, 4, 2, 6, 2, 5, 3, 6: b0 = 29/8, b1 = 13/8, b2 = 5/8, RSS = 1.625 on 5 dof,
    // TSS = 131 − 29²/8 = 25.875.
    let x1 = [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0];
    let x2 = [-1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0];
    let x: Vec<Vec<f64>> = x1.iter().zip(x2).map(|(a, b)| vec![*a, b]).collect();
    let y = [1.0, 4.0, 2.0, 6.0, 2.0, 5.0, 3.0, 6.0];
    let f = ols(&names(&["a", "b"]), &x, &y).unwrap();
    let se = (1.625f64 / 5.0 / 8.0).sqrt();
    for (c, v) in f
        .coefficients
        .iter()
        .zip([29.0 / 8.0, 13.0 / 8.0, 5.0 / 8.0])
    {
        close(c.estimate, v, 1e-12);
        close(c.se, se, 1e-12);
        close(c.lo, v - T975_5 * se, 1e-9);
        close(c.hi, v + T975_5 * se, 1e-9);
    }
    assert_eq!(f.dof, 5);
    close(f.r2, 1.0 - 1.625 / 25.875, 1e-12);
    close(f.adj_r2, 1.0 - (1.625 / 25.875) * 7.0 / 5.0, 1e-12);
    close(f.residual_std, (1.625f64 / 5.0).sqrt(), 1e-12);
}

#[test]
fn leaving_a_group_out_predicts_its_mean_from_the_others() {
    // Groups a (x 0), b (x 1, two rows with mean y 1), c (x 2): each refit is the line
    // through the other two groups; errors predicted − observed: −3, 1.5, −3.
    let x = vec![vec![0.0], vec![1.0], vec![1.0], vec![2.0]];
    let y = [0.0, 0.5, 1.5, 5.0];
    let groups = names(&["a", "b", "b", "c"]);
    let logo = leave_one_group_out(&names(&["x"]), &x, &y, &groups).unwrap();
    let got: Vec<(&str, usize, f64, f64)> = logo
        .groups
        .iter()
        .map(|g| (g.group.as_str(), g.rows, g.observed, g.error.unwrap()))
        .collect();
    let want = [("a", 1, 0.0, -3.0), ("b", 2, 1.0, 1.5), ("c", 1, 5.0, -3.0)];
    for (g, w) in got.iter().zip(want) {
        assert_eq!((g.0, g.1), (w.0, w.1));
        close(g.2, w.2, 1e-12);
        close(g.3, w.3, 1e-12);
    }
    close(logo.rms.unwrap(), 6.75f64.sqrt(), 1e-12);
    // A group whose removal leaves a single x value cannot be predicted: said, not fatal.
    let logo = leave_one_group_out(&names(&["x"]), &x[..3], &y[..3], &groups[..3]).unwrap();
    assert!(logo.groups.iter().all(|g| g.error.is_none()));
    assert_eq!(
        logo.groups[0].refused.as_deref(),
        Some("the predictor x is constant over the runs")
    );
    assert_eq!(logo.rms, None);
    assert_eq!(
        leave_one_group_out(&names(&["x"]), &x, &y, &names(&["a"; 4])),
        Err(RegressionError::TooFewGroups(1))
    );
}

#[test]
fn bad_designs_are_refused_by_name() {
    let x: Vec<Vec<f64>> = (0..6)
        .map(|i| {
            let (a, b) = (f64::from(i), f64::from(i * i % 5));
            vec![a, b, 0.7, a + 2.0 * b - 1.0]
        })
        .collect();
    let y: Vec<f64> = (0..6).map(|i| f64::from(i).sin()).collect();
    let pick = |cols: &[usize]| -> Vec<Vec<f64>> {
        x.iter()
            .map(|r| cols.iter().map(|&c| r[c]).collect())
            .collect()
    };
    assert_eq!(
        ols(&names(&["a", "b"]), &pick(&[0, 1])[..3], &y[..3]),
        Err(RegressionError::TooFewRows {
            rows: 3,
            predictors: 2,
            needed: 4
        })
    );
    assert_eq!(
        ols(&names(&["a", "c"]), &pick(&[0, 2]), &y),
        Err(RegressionError::Constant("c".into()))
    );
    // A flatness of 1 that the box search returns as 1 - 1.6e-12 for some grains is 1.
    let mut noisy = pick(&[0, 2]);
    noisy[2][1] = 0.7 * (1.0 - 1.6e-12);
    assert_eq!(
        ols(&names(&["a", "c"]), &noisy, &y),
        Err(RegressionError::Constant("c".into()))
    );
    let e = ols(&names(&["a", "b", "d"]), &pick(&[0, 1, 3]), &y).unwrap_err();
    assert_eq!(
        e,
        RegressionError::Collinear {
            predictors: names(&["a", "b", "d"]),
            distinct_rows: 6,
            coefficients: 4
        }
    );
    assert!(e.to_string().contains("a, b, d are collinear"), "{e}");
    assert_eq!(
        ols(&[], &vec![vec![]; 6], &y),
        Err(RegressionError::NoPredictors)
    );
    assert_eq!(
        ols(&names(&["a"]), &pick(&[0]), &[1.0; 6]),
        Err(RegressionError::ConstantResponse)
    );
    let mut bad = pick(&[0, 1]);
    bad[4][1] = f64::NAN;
    assert_eq!(
        ols(&names(&["a", "b"]), &bad, &y),
        Err(RegressionError::NotFinite {
            name: "b".into(),
            row: 4
        })
    );
}
