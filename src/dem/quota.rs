//! Whole counts from shares: `total` split by `shares` (summing to 1) and rounded by the
//! largest remainders (Hamilton's method), so that the counts sum to `total`; a tie goes
//! to the earlier share. Size classes (`scene::sizes`) and the benchmarks' polydisperse
//! packings count their grains with it.

/// `total` split by `shares`, each count `floor(total share)` plus one for the largest
/// remainders until the counts sum to `total`.
pub fn largest_remainder(total: usize, shares: &[f64]) -> Vec<usize> {
    let exact: Vec<f64> = shares.iter().map(|s| s * total as f64).collect();
    let mut counts: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
    let mut order: Vec<usize> = (0..counts.len()).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    let short = total.saturating_sub(counts.iter().sum());
    for &k in order.iter().cycle().take(short) {
        counts[k] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_sum_to_the_total_and_ties_go_first() {
        assert_eq!(largest_remainder(10, &[0.25, 0.75]), vec![3, 7]);
        assert_eq!(largest_remainder(2, &[0.25, 0.25, 0.5]), vec![1, 0, 1]);
        assert_eq!(
            largest_remainder(900, &[1.0 / 9.0, 8.0 / 9.0]),
            vec![100, 800]
        );
        let c = largest_remainder(7, &[1.0 / 3.0; 3]);
        assert_eq!(c, vec![3, 2, 2]);
    }
}
