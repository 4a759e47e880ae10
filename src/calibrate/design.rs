//! Space-filling designs and quasi-random samples on the unit cube.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Grid cells per dimension for d = 1 and d = 2; sample size for d ≥ 3.
const GRID_1D: usize = 201;
const GRID_2D: usize = 81;
const SAMPLE_ND: usize = 20_000;
/// Fixed scramble of the quasi-random sample for d ≥ 3.
const SAMPLE_SEED: u32 = 0x5eed_cafe;
/// How many Owen scramblings the design picks the best from.
const SCRAMBLES: usize = 32;

/// `n` points of an Owen-scrambled Sobol sequence in `[0, 1)^d` (d ≤ 256).
pub fn sobol_unit(n: usize, d: usize, seed: u32) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            (0..d)
                .map(|j| f64::from(sobol_burley::sample(i as u32, j as u32, seed)))
                .collect()
        })
        .collect()
}

/// Smallest pairwise Euclidean distance (infinite for fewer than 2 points).
pub fn min_distance(points: &[Vec<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            let d2: f64 = a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum();
            best = best.min(d2.sqrt());
        }
    }
    best
}

/// A space-filling design of `n` points in the unit cube: of several
/// scrambled Sobol sequences (scrambles drawn from `rng`), the one whose
/// closest pair of points is farthest apart (maximin).
pub fn unit_design(n: usize, d: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    let mut best: Option<(f64, Vec<Vec<f64>>)> = None;
    for _ in 0..SCRAMBLES {
        let seed: u32 = rng.random();
        let pts = sobol_unit(n, d, seed);
        let score = min_distance(&pts);
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, pts));
        }
    }
    best.map(|(_, p)| p).unwrap_or_default()
}

/// Maps unit coordinates to parameter units.
pub fn from_unit(u: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    u.iter()
        .zip(bounds)
        .map(|(v, (lo, hi))| lo + v * (hi - lo))
        .collect()
}

/// Maps parameter units to unit coordinates.
pub fn to_unit(x: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    x.iter()
        .zip(bounds)
        .map(|(v, (lo, hi))| (v - lo) / (hi - lo))
        .collect()
}

/// A space-filling design of `n` points within `bounds` (parameter units),
/// reproducible from `seed`.
pub fn space_filling(bounds: &[(f64, f64)], n: usize, seed: u64) -> Vec<Vec<f64>> {
    use rand::SeedableRng;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    unit_design(n, bounds.len(), &mut rng)
        .iter()
        .map(|u| from_unit(u, bounds))
        .collect()
}

/// Cell-centred grid (d ≤ 2) or fixed Sobol sample (d ≥ 3) in a box.
pub(super) fn evaluation_points(
    lo: &[f64],
    hi: &[f64],
    cells: usize,
) -> (Vec<Vec<f64>>, Option<Vec<usize>>) {
    let d = lo.len();
    let centre = |j: usize, i: usize| lo[j] + (i as f64 + 0.5) * (hi[j] - lo[j]) / cells as f64;
    match d {
        1 => (
            (0..cells).map(|i| vec![centre(0, i)]).collect(),
            Some(vec![cells]),
        ),
        2 => {
            let pts = (0..cells * cells).map(|k| vec![centre(0, k / cells), centre(1, k % cells)]);
            (pts.collect(), Some(vec![cells, cells]))
        }
        _ => {
            let pts = sobol_unit(SAMPLE_ND, d, SAMPLE_SEED).into_iter().map(|u| {
                u.iter()
                    .enumerate()
                    .map(|(j, v)| lo[j] + v * (hi[j] - lo[j]))
                    .collect()
            });
            (pts.collect(), None)
        }
    }
}

pub(super) fn default_cells(d: usize) -> usize {
    if d == 1 { GRID_1D } else { GRID_2D }
}
