//! How finely the step's parallel loops split over the threads of the pool the step runs
//! in: not into pieces smaller than about 100 µs of one core's work, so that a loop with
//! less work than two such pieces runs on the calling thread alone.
//!
//! A piece handed to another thread pays for waking it when it has gone to sleep since the
//! last loop (rayon's idle threads spin only briefly), and for moving the data the other
//! core wrote last. On a 2-core KVM guest of 2026-12-17 a condvar round trip between two
//! threads took 51–56 µs and a cache line's round trip 350–580 ns, and the 2,150-grain
//! collapse ran 60 % slower on 2 threads than on 1 with pieces of 256 bodies or 1,024
//! spheres; with the sizes below it runs as fast on 2 threads as on 1, and a 50,000-grain
//! packing still splits into tens of pieces (docs/performance.md). The sizes change where
//! loops split, never what they compute: the same bits either way.
//!
//! Each size is 100 µs over the cost per item measured in that collapse on 1 thread
//! (`stage_s_collapse`), rounded to a power of two.

use std::cell::Cell;

/// Spheres placed from their body's pose (about 4 ns each).
pub(crate) const POSE_PIECE: usize = 16_384;
/// Bodies gathered and integrated (about 60 ns each).
pub(crate) const BODY_PIECE: usize = 2_048;
/// Bodies checked by the sleep rule's pass (cheaper than integrating them).
pub(crate) const SLEEP_PIECE: usize = 4_096;
/// Sphere–wall slots evaluated (about 20 ns each).
pub(crate) const WALL_PIECE: usize = 4_096;
/// Blocks of the contact pass (1,024 candidates each, about 9 ns a candidate).
pub(crate) const PAIR_PIECE_BLOCKS: usize = 12;
/// Blocks of the pass over contacts opened since the last rebuild (512 contacts each).
pub(crate) const BOOK_PIECE_BLOCKS: usize = 8;
/// Candidates reoriented after a rebuild (a compare and a swap each).
pub(crate) const CANDIDATE_PIECE: usize = 65_536;
/// Potential-particle pairs or wall slots (a minimax solve each: microseconds).
pub(crate) const POTENTIAL_PIECE: usize = 64;
/// Spheres of a scan in the broad phase (a bound, a cell index: a nanosecond or two each).
pub(crate) const SCAN_PIECE: usize = 65_536;

thread_local! {
    /// Set on a thread under [`finest`].
    static FINEST: Cell<bool> = const { Cell::new(false) };
}

/// The smallest piece of a loop of `piece`-sized pieces started on this thread: `piece`, or
/// 1 under [`finest`]. Read on the thread that starts the loop.
pub(crate) fn piece(piece: usize) -> usize {
    if FINEST.with(Cell::get) { 1 } else { piece }
}

/// While alive, every loop started on this thread splits down to single items wherever
/// another thread steals: see [`finest_on`].
struct Finest {
    was: bool,
}

impl Drop for Finest {
    fn drop(&mut self) {
        FINEST.with(|f| f.set(self.was));
    }
}

fn finest() -> Finest {
    Finest {
        was: FINEST.with(|f| f.replace(true)),
    }
}

/// Runs `f` on a new pool of `threads` threads, every loop of the steps it runs split down
/// to single items wherever another thread steals, whatever the scene's size: how checks
/// that results do not depend on the thread count make sure that loops do split (a small
/// scene's would not, in sized pieces, and the check could not fail).
pub fn finest_on<T: Send>(
    threads: usize,
    f: impl FnOnce() -> T + Send,
) -> Result<T, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok(pool.install(|| {
        let _finest = finest();
        f()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finest_splits_to_single_items_and_restores() {
        assert_eq!(piece(64), 64);
        {
            let _outer = finest();
            assert_eq!(piece(64), 1);
            {
                let _inner = finest();
                assert_eq!(piece(64), 1);
            }
            assert_eq!(piece(64), 1);
        }
        assert_eq!(piece(64), 64);
    }

    /// The bits of a falling, settling box of 300 grains after 1,500 steps on `threads`
    /// threads, in sized pieces or the finest.
    fn bits(threads: usize, finest_pieces: bool) -> Vec<u64> {
        let settle = || {
            let mut w = crate::dem::world::lattice_box(7);
            w.run(1500).unwrap();
            let b = w.bodies();
            (b.position.iter().chain(&b.velocity))
                .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                .collect()
        };
        if finest_pieces {
            finest_on(threads, settle).unwrap()
        } else {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads);
            pool.build().unwrap().install(settle)
        }
    }

    #[test]
    fn how_steps_split_never_changes_the_bits() {
        // 300 grains do not split in sized pieces: on 2 threads, the finest pieces split
        // every loop.
        let serial = bits(1, false);
        assert_eq!(serial, bits(2, false));
        assert_eq!(serial, bits(2, true));
    }
}
