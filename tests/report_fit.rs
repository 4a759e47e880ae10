//! The size-effect fit recovers known parameters from noisy data, and its standard errors
//! match the scatter of the estimates over many noise draws.

use aor_campaign::report::fit::fit_size_effect;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const SIZES: [f64; 7] = [2150.0, 2468.0, 5000.0, 10000.0, 20000.0, 30000.0, 50000.0];
const A: f64 = 30.0;
const B: f64 = 8.0;
const C: f64 = -2e-4;
const NOISE: f64 = 0.3;

fn draw(seed: u64) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, NOISE).unwrap();
    SIZES
        .iter()
        .flat_map(|&n| std::iter::repeat_n(n, 10))
        .map(|n| (n, A + B * (C * n).exp() + noise.sample(&mut rng)))
        .collect()
}

#[test]
fn recovers_known_parameters_within_their_errors() {
    let data = draw(7);
    let f = fit_size_effect(&data).unwrap();
    assert_eq!(f.n, 70);
    assert!((f.a - A).abs() < 3.0 * f.se_a, "a {} ± {}", f.a, f.se_a);
    assert!((f.b - B).abs() < 3.0 * f.se_b, "b {} ± {}", f.b, f.se_b);
    assert!((f.c - C).abs() < 3.0 * f.se_c, "c {} ± {}", f.c, f.se_c);
    // Informative errors: well under the effect sizes.
    assert!(
        f.se_a < 0.3 && f.se_b < 1.0 && f.se_c < 0.3 * C.abs(),
        "{f:?}"
    );
    let (inf, err) = f.alpha_inf().unwrap();
    assert_eq!((inf, err), (f.a, f.se_a));
    // Least squares: no worse than the true curve, and the residual variance (over n - 3)
    // estimates the variance of the noise actually drawn.
    let noise_ss: f64 = data
        .iter()
        .map(|&(n, y)| (y - A - B * (C * n).exp()).powi(2))
        .sum();
    assert!(f.rss <= noise_ss);
    let s = (f.rss / (f.n - 3) as f64).sqrt();
    let drawn = (noise_ss / f.n as f64).sqrt();
    assert!(
        (s - drawn).abs() < 0.05 * drawn,
        "residual std {s} against the drawn {drawn}"
    );
}

#[test]
fn standard_errors_match_the_scatter_of_the_estimates() {
    let fits: Vec<_> = (0..200)
        .map(|s| fit_size_effect(&draw(1000 + s)).unwrap())
        .collect();
    let spread = |v: Vec<f64>| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (
            m,
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt(),
        )
    };
    let (mean_a, sd_a) = spread(fits.iter().map(|f| f.a).collect());
    let (_, sd_c) = spread(fits.iter().map(|f| f.c).collect());
    let se_a = fits.iter().map(|f| f.se_a).sum::<f64>() / fits.len() as f64;
    let se_c = fits.iter().map(|f| f.se_c).sum::<f64>() / fits.len() as f64;
    assert!(
        (mean_a - A).abs() < 3.0 * sd_a / (fits.len() as f64).sqrt() + 0.02,
        "bias {mean_a}"
    );
    assert!(
        (se_a / sd_a - 1.0).abs() < 0.25,
        "se_a {se_a} against the scatter {sd_a}"
    );
    assert!(
        (se_c / sd_c - 1.0).abs() < 0.25,
        "se_c {se_c} against the scatter {sd_c}"
    );
}
