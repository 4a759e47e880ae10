//! Persistent contact slots across list rebuilds: the one merge every contact set uses
//! (clump pairs and walls in `world`, potential-particle pairs and walls in `potential`).

/// Merges sorted candidates `(key, i, j)` with the old slots and their outputs (both sorted
/// by key): a key that persists keeps its slot's state (`make(key, i, j, Some(old))`) and
/// output, a new key starts afresh (`make(key, i, j, None)`, `O::default()`), and each old
/// slot whose key is gone is handed to `close` (to book what it dissipated and stored).
pub(crate) fn merge<S, O: Copy + Default, K: Ord + Copy>(
    old: Vec<S>,
    old_out: Vec<O>,
    cand: &[(K, u32, u32)],
    key: impl Fn(&S) -> K,
    make: impl Fn(K, u32, u32, Option<&S>) -> S,
    mut close: impl FnMut(&S),
) -> (Vec<S>, Vec<O>) {
    let mut slots = Vec::with_capacity(cand.len());
    let mut out = Vec::with_capacity(cand.len());
    let mut o = 0;
    for &(k, i, j) in cand {
        while o < old.len() && key(&old[o]) < k {
            close(&old[o]);
            o += 1;
        }
        if o < old.len() && key(&old[o]) == k {
            slots.push(make(k, i, j, Some(&old[o])));
            out.push(old_out[o]);
            o += 1;
        } else {
            slots.push(make(k, i, j, None));
            out.push(O::default());
        }
    }
    for s in &old[o..] {
        close(s);
    }
    (slots, out)
}
