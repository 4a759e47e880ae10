//! Consecutive pieces of a slice, of given bounds, as an indexed parallel iterator (the
//! contacts of each block of candidates in the contact pass). Zipped with per-block
//! columns, each item gets its own piece to write, without a list of sub-slices built every
//! step.

use rayon::iter::plumbing::{Consumer, Producer, ProducerCallback, UnindexedConsumer, bridge};
use rayon::prelude::*;

/// A slice that splits in two: `&[T]` or `&mut [T]`.
pub trait Part: Sized + Send + Default {
    fn split(self, at: usize) -> (Self, Self);
}

impl<T: Sync> Part for &[T] {
    fn split(self, at: usize) -> (Self, Self) {
        self.split_at(at)
    }
}

impl<T: Send> Part for &mut [T] {
    fn split(self, at: usize) -> (Self, Self) {
        self.split_at_mut(at)
    }
}

/// Piece `p` of `part` is `bounds[p] - bounds[0] .. bounds[p + 1] - bounds[0]`.
pub struct Pieces<'b, P>(Split<'b, P>);

impl<'b, P: Part> Pieces<'b, P> {
    /// `bounds` (one more than the pieces, non-decreasing) are indices into the slice that
    /// `part` is the whole of, from `bounds[0]`.
    pub fn new(part: P, bounds: &'b [u32]) -> Self {
        assert!(!bounds.is_empty(), "bounds of no piece: [0]");
        Self(Split { part, bounds })
    }
}

/// The producer of [`Pieces`], and the iterator over a share of them.
struct Split<'b, P> {
    part: P,
    bounds: &'b [u32],
}

impl<P: Part> Split<'_, P> {
    fn pieces(&self) -> usize {
        self.bounds.len() - 1
    }

    fn split_at(self, index: usize) -> (Self, Self) {
        let at = (self.bounds[index] - self.bounds[0]) as usize;
        let (left, right) = self.part.split(at);
        (
            Self {
                part: left,
                bounds: &self.bounds[..=index],
            },
            Self {
                part: right,
                bounds: &self.bounds[index..],
            },
        )
    }
}

impl<P: Part> Iterator for Split<'_, P> {
    type Item = P;

    fn next(&mut self) -> Option<P> {
        if self.pieces() == 0 {
            return None;
        }
        let n = (self.bounds[1] - self.bounds[0]) as usize;
        let (head, tail) = std::mem::take(&mut self.part).split(n);
        self.part = tail;
        self.bounds = &self.bounds[1..];
        Some(head)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.pieces(), Some(self.pieces()))
    }
}

impl<P: Part> DoubleEndedIterator for Split<'_, P> {
    fn next_back(&mut self) -> Option<P> {
        let p = self.pieces();
        if p == 0 {
            return None;
        }
        let at = (self.bounds[p - 1] - self.bounds[0]) as usize;
        let (head, tail) = std::mem::take(&mut self.part).split(at);
        self.part = head;
        self.bounds = &self.bounds[..p];
        Some(tail)
    }
}

impl<P: Part> ExactSizeIterator for Split<'_, P> {}

impl<P: Part> ParallelIterator for Pieces<'_, P> {
    type Item = P;

    fn drive_unindexed<C: UnindexedConsumer<P>>(self, consumer: C) -> C::Result {
        bridge(self, consumer)
    }

    fn opt_len(&self) -> Option<usize> {
        Some(self.0.pieces())
    }
}

impl<P: Part> IndexedParallelIterator for Pieces<'_, P> {
    fn drive<C: Consumer<P>>(self, consumer: C) -> C::Result {
        bridge(self, consumer)
    }

    fn len(&self) -> usize {
        self.0.pieces()
    }

    fn with_producer<CB: ProducerCallback<P>>(self, callback: CB) -> CB::Output {
        callback.callback(self.0)
    }
}

impl<P: Part> Producer for Split<'_, P> {
    type Item = P;
    type IntoIter = Self;

    fn into_iter(self) -> Self {
        self
    }

    fn split_at(self, index: usize) -> (Self, Self) {
        Split::split_at(self, index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every piece once, in order, with its own elements, however the threads split it;
    /// empty pieces included; forwards, backwards and zipped with a column.
    #[test]
    fn pieces_cover_the_slice_in_order() {
        let bounds = [3u32, 5, 5, 9, 10, 16];
        let mut data: Vec<u32> = (0..13).collect();
        let expected: Vec<Vec<u32>> = vec![
            vec![0, 1],
            vec![],
            vec![2, 3, 4, 5],
            vec![6],
            vec![7, 8, 9, 10, 11, 12],
        ];
        let split = |data| Pieces::new(data, &bounds).0;
        let seq: Vec<Vec<u32>> = split(&data[..]).map(|p| p.to_vec()).collect();
        assert_eq!(seq, expected);
        let back: Vec<Vec<u32>> = split(&data[..]).rev().map(|p| p.to_vec()).collect();
        assert_eq!(back, expected.iter().rev().cloned().collect::<Vec<_>>());
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let tags = vec![10u32, 20, 30, 40, 50];
                (Pieces::new(&mut data[..], &bounds), tags.par_iter())
                    .into_par_iter()
                    .with_max_len(1)
                    .for_each(|(p, &tag)| p.iter_mut().for_each(|x| *x += tag));
                let par: Vec<Vec<u32>> = Pieces::new(&data[..], &bounds)
                    .into_par_iter()
                    .map(|p| p.to_vec())
                    .collect();
                let tagged: Vec<Vec<u32>> = expected
                    .iter()
                    .zip(&tags)
                    .map(|(e, &t)| e.iter().map(|x| x + t).collect())
                    .collect();
                assert_eq!(par, tagged);
                (Pieces::new(&mut data[..], &bounds), tags.par_iter())
                    .into_par_iter()
                    .for_each(|(p, &tag)| p.iter_mut().for_each(|x| *x -= tag));
            });
        }
    }
}
