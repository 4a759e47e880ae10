//! Persistent contact slots across list rebuilds: the merge of the contact stores that keep
//! a slot per candidate (`contact::list`: sphere–wall, potential-particle pairs and walls;
//! the clump world's sphere pairs keep state only where they touch, see `world::pairs`).
//!
//! The merge works in the old lists' storage: the new list never lives beside the old one,
//! so a rebuild needs no second copy of the contact state.

/// Slot index meaning "no old slot".
const NONE: u32 = u32::MAX;

/// Merges the new candidates `cand(0) .. cand(n_new - 1)`, each `(key, i, j)` and sorted by
/// key, into `slots` and their outputs `out` (sorted by key too: old slot `o` has key
/// `key(o, &slots[o])`), in place. A key that
/// persists keeps its slot's state and output (`keep(slot, i, j)` may update what the slot
/// names), a new key starts afresh (`fresh(key, i, j)`, `O::default()`), and each old slot
/// whose key is gone is handed to `close` (to book what it dissipated and stored).
#[allow(clippy::too_many_arguments)]
pub(crate) fn merge<S: Default, O: Copy + Default, K: Ord + Copy>(
    slots: &mut Vec<S>,
    out: &mut Vec<O>,
    n_new: usize,
    cand: impl Fn(usize) -> (K, u32, u32),
    key: impl Fn(usize, &S) -> K,
    fresh: impl Fn(K, u32, u32) -> S,
    keep: impl Fn(&mut S, u32, u32),
    mut close: impl FnMut(&S),
) {
    debug_assert_eq!(slots.len(), out.len());
    // Where each new slot's state comes from. Both lists are sorted by key, so the kept
    // sources increase with the new index: the moves below can be done in place.
    let mut source = vec![NONE; n_new];
    let mut o = 0;
    for (k, src) in source.iter_mut().enumerate() {
        let (kk, _, _) = cand(k);
        while o < slots.len() && key(o, &slots[o]) < kk {
            close(&slots[o]);
            o += 1;
        }
        if o < slots.len() && key(o, &slots[o]) == kk {
            *src = o as u32;
            o += 1;
        }
    }
    for s in &slots[o..] {
        close(s);
    }
    let len = slots.len().max(n_new);
    slots.resize_with(len, S::default);
    out.resize(len, O::default());
    // Moves to a lower index, in increasing order: the target holds a closed slot or one
    // already moved lower. Then moves to a higher index, in decreasing order: the target holds
    // a closed slot or one already moved higher.
    for (k, &src) in source.iter().enumerate() {
        if src != NONE && (src as usize) > k {
            slots.swap(k, src as usize);
            out[k] = out[src as usize];
        }
    }
    for (k, &src) in source.iter().enumerate().rev() {
        if src != NONE && (src as usize) < k {
            slots.swap(k, src as usize);
            out[k] = out[src as usize];
        }
    }
    slots.truncate(n_new);
    out.truncate(n_new);
    for (k, &src) in source.iter().enumerate() {
        let (kk, i, j) = cand(k);
        if src == NONE {
            slots[k] = fresh(kk, i, j);
            out[k] = O::default();
        } else {
            keep(&mut slots[k], i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// `(key, payload)`: the payload tells which old slot a kept state came from.
    #[derive(Default, Debug, PartialEq)]
    struct Slot {
        key: u32,
        from_old: Option<u32>,
        j: u32,
    }

    /// Against the plain two-list merge, on random old and new key sets (growing, shrinking,
    /// disjoint, identical): every kept key keeps its state and output, new keys start afresh,
    /// and exactly the gone keys are closed.
    #[test]
    fn in_place_merge_matches_a_two_list_merge() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for case in 0..300 {
            let universe = rng.random_range(1..200u32);
            let pick = |rng: &mut ChaCha8Rng, p: f64| -> Vec<u32> {
                (0..universe).filter(|_| rng.random_bool(p)).collect()
            };
            let old_keys = pick(&mut rng, [0.1, 0.5, 0.9][case % 3]);
            let new_keys = if case % 7 == 0 {
                old_keys.clone()
            } else {
                pick(&mut rng, [0.9, 0.5, 0.1][case % 3])
            };
            let mut slots: Vec<Slot> = old_keys
                .iter()
                .map(|&k| Slot {
                    key: k,
                    from_old: Some(k),
                    j: 0,
                })
                .collect();
            let mut out: Vec<u64> = old_keys.iter().map(|&k| 1000 + k as u64).collect();
            let mut closed = Vec::new();
            merge(
                &mut slots,
                &mut out,
                new_keys.len(),
                |k| (new_keys[k], k as u32, 7 * new_keys[k]),
                |_, s| s.key,
                |key, _, j| Slot {
                    key,
                    from_old: None,
                    j,
                },
                |s, _, j| s.j = j,
                |s| closed.push(s.key),
            );
            let expect: Vec<Slot> = new_keys
                .iter()
                .map(|&k| Slot {
                    key: k,
                    from_old: old_keys.binary_search(&k).ok().map(|_| k),
                    j: 7 * k,
                })
                .collect();
            assert_eq!(slots, expect, "case {case}");
            let expect_out: Vec<u64> = new_keys
                .iter()
                .map(|&k| {
                    if old_keys.binary_search(&k).is_ok() {
                        1000 + k as u64
                    } else {
                        0
                    }
                })
                .collect();
            assert_eq!(out, expect_out, "case {case}");
            let gone: Vec<u32> = old_keys
                .iter()
                .copied()
                .filter(|k| new_keys.binary_search(k).is_err())
                .collect();
            assert_eq!(closed, gone, "case {case}");
        }
    }
}
