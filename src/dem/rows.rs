//! Compressed rows: items `(owner, entry)` grouped by owner, each row in the items' order.
//! The gather order that keeps force sums independent of the thread count, and the counting
//! sort of the broad phase's pairs.

/// Compressed rows `(start, entries)` from `(owner, entry)` pairs, entries in given order:
/// the fixed gather order that keeps sums independent of the thread count.
pub(crate) fn csr(
    n: usize,
    items: impl Iterator<Item = (u32, u32)> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for (owner, _) in items.clone() {
        start[owner as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut entries = vec![0u32; start[n] as usize];
    for (owner, e) in items {
        entries[fill[owner as usize] as usize] = e;
        fill[owner as usize] += 1;
    }
    (start, entries)
}
