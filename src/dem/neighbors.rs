//! Broad phase: a uniform cell grid over the member spheres, giving every pair of spheres of
//! different bodies whose surfaces are closer than the Verlet skin. Cost is linear in the
//! number of spheres; the list stays valid until a sphere has moved half the skin.
//!
//! The spheres are copied into cell order first, so that the scan reads memory in order,
//! and each cell is paired with itself and its 13 forward neighbours only (each pair of
//! cells once): the scan is the broad phase's cost, and both halve it.

use super::rows::csr;
use super::split::{SCAN_PIECE, piece};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Cells handled per parallel task; fixed, so the output order never depends on threads.
const CELL_CHUNK: usize = 2048;

/// A sphere as the scan reads it: centre, radius, body, index.
#[derive(Clone, Copy)]
struct Packed {
    p: [f64; 3],
    r: f64,
    body: u32,
    id: u32,
}

/// Candidate pairs `(i, j)`, `i < j`, of spheres of different bodies with
/// `|p_i - p_j| < r_i + r_j + skin`, each pair once, sorted by `(i, j)`.
pub fn candidate_pairs(
    position: &[Vector3<f64>],
    radius: &[f64],
    body: &[u32],
    skin: f64,
) -> Vec<(u32, u32)> {
    let n = position.len();
    if n < 2 {
        return Vec::new();
    }
    let grid = Grid::over(position, radius, skin);
    let (start, packed) = grid.pack(position, radius, body);
    let chunks: Vec<Vec<(u32, u32)>> = (0..grid.n_cells.div_ceil(CELL_CHUNK))
        .into_par_iter()
        .map(|chunk| grid.scan(chunk, &start, &packed, skin))
        .collect();
    drop(packed);
    sort_rows(n, chunks)
}

/// The cell grid [`candidate_pairs`] builds over these spheres, counted (the benchmark's
/// statistics; the scan does not use it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellCounts {
    /// The cells' width, m.
    pub width: f64,
    /// Cells of the grid (without its empty border).
    pub cells: usize,
    /// Cells that hold a sphere.
    pub occupied: usize,
    pub spheres: usize,
}

impl CellCounts {
    /// Mean spheres per cell that holds one.
    pub fn spheres_per_occupied_cell(&self) -> f64 {
        self.spheres as f64 / self.occupied.max(1) as f64
    }
}

/// [`CellCounts`] of the grid over these spheres for a skin of `skin`.
pub fn cell_counts(position: &[Vector3<f64>], radius: &[f64], skin: f64) -> CellCounts {
    if position.is_empty() {
        return CellCounts {
            width: 0.0,
            cells: 0,
            occupied: 0,
            spheres: 0,
        };
    }
    let grid = Grid::over(position, radius, skin);
    let mut held = vec![false; grid.n_cells];
    for p in position {
        held[grid.cell(p)] = true;
    }
    CellCounts {
        width: grid.h,
        cells: grid.dims.iter().product(),
        occupied: held.iter().filter(|h| **h).count(),
        spheres: position.len(),
    }
}

/// The cell grid: cells at least one cut-off wide, with a layer of empty cells on every
/// side, so that a cell's neighbours need no bounds test; in z-major order the cells
/// dx = -1, 0, 1 of a row are consecutive, and so are their spheres in the packed copy.
struct Grid {
    lo: Vector3<f64>,
    h: f64,
    dims: [usize; 3],
    nx: usize,
    ny: usize,
    n_cells: usize,
}

impl Grid {
    fn over(position: &[Vector3<f64>], radius: &[f64], skin: f64) -> Self {
        let n = position.len();
        let r_max = (radius.par_iter().copied())
            .with_min_len(piece(SCAN_PIECE))
            .reduce(|| 0.0, f64::max);
        // Minima and maxima are exact in any order: the same box on any number of threads.
        let empty = || {
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            )
        };
        let (lo, hi) = position
            .par_iter()
            .with_min_len(piece(SCAN_PIECE))
            .fold(empty, |(lo, hi), p| (lo.inf(p), hi.sup(p)))
            .reduce(empty, |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)));
        let extent = hi - lo;
        // Coarser than the cut-off if a few far-flung spheres would make the grid much
        // larger than the number of spheres.
        let mut h = 2.0 * r_max + skin;
        let cells_for = |h: f64| -> [usize; 3] {
            [0, 1, 2].map(|k| ((extent[k] / h).floor() as usize + 1).max(1))
        };
        let mut dims = cells_for(h);
        while (dims[0] * dims[1] * dims[2]) > 8 * n + 1024 {
            h *= 1.5;
            dims = cells_for(h);
        }
        let (nx, ny) = (dims[0] + 2, dims[1] + 2);
        Self {
            lo,
            h,
            dims,
            nx,
            ny,
            n_cells: nx * ny * (dims[2] + 2),
        }
    }

    /// The padded linear index of the cell holding `p`.
    #[inline]
    fn cell(&self, p: &Vector3<f64>) -> usize {
        let c = [0, 1, 2].map(|k| (((p[k] - self.lo[k]) / self.h) as usize).min(self.dims[k] - 1));
        ((c[2] + 1) * self.ny + c[1] + 1) * self.nx + c[0] + 1
    }

    /// Counting sort of the spheres by cell: each cell's first packed sphere, and the
    /// packed copy.
    fn pack(
        &self,
        position: &[Vector3<f64>],
        radius: &[f64],
        body: &[u32],
    ) -> (Vec<u32>, Vec<Packed>) {
        let cells: Vec<u32> = position
            .par_iter()
            .with_min_len(piece(SCAN_PIECE))
            .map(|p| self.cell(p) as u32)
            .collect();
        let mut start = vec![0u32; self.n_cells + 1];
        for &c in &cells {
            start[c as usize + 1] += 1;
        }
        for c in 0..self.n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut packed = vec![
            Packed {
                p: [0.0; 3],
                r: 0.0,
                body: 0,
                id: 0
            };
            position.len()
        ];
        for (i, &c) in cells.iter().enumerate() {
            let p = &position[i];
            packed[fill[c as usize] as usize] = Packed {
                p: [p.x, p.y, p.z],
                r: radius[i],
                body: body[i],
                id: i as u32,
            };
            fill[c as usize] += 1;
        }
        (start, packed)
    }

    /// The pairs of one chunk of cells: each cell with itself and its 13 forward neighbours.
    fn scan(&self, chunk: usize, start: &[u32], packed: &[Packed], skin: f64) -> Vec<(u32, u32)> {
        let (nx, ny) = (self.nx, self.ny);
        // The 13 forward neighbours as runs of consecutive cells: (+1, 0, 0), then the rows
        // (dy, dz) = (1, 0), (-1, 1), (0, 1), (1, 1), each dx = -1..1.
        let row = |dy: isize, dz: isize| dz * (nx * ny) as isize + dy * nx as isize - 1;
        let runs: [(isize, usize); 5] = [
            (1, 1),
            (row(1, 0), 3),
            (row(-1, 1), 3),
            (row(0, 1), 3),
            (row(1, 1), 3),
        ];
        let near = |a: &Packed, b: &Packed| {
            let d = [b.p[0] - a.p[0], b.p[1] - a.p[1], b.p[2] - a.p[2]];
            let cut = a.r + b.r + skin;
            a.body != b.body && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut
        };
        let ordered = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
        let first = chunk * CELL_CHUNK;
        let last = (first + CELL_CHUNK).min(self.n_cells);
        // About 2 pairs per sphere in a dense packing: room for that, so that the list is
        // not grown (and copied, and left behind) step by step.
        let own_spheres = (start[last] - start[first]) as usize;
        let mut out = Vec::with_capacity(3 * own_spheres);
        let mut hits: Vec<u32> = Vec::new();
        for cell in first..last {
            let own = &packed[start[cell] as usize..start[cell + 1] as usize];
            if own.is_empty() {
                continue;
            }
            for (k, a) in own.iter().enumerate() {
                for b in &own[k + 1..] {
                    if near(a, b) {
                        out.push(ordered(a.id, b.id));
                    }
                }
            }
            for &(offset, count) in &runs {
                // Inside the padded grid: an occupied cell is never on its border.
                let c0 = (cell as isize + offset) as usize;
                let theirs = &packed[start[c0] as usize..start[c0 + count] as usize];
                if hits.len() < theirs.len() {
                    hits.resize(theirs.len(), 0);
                }
                for a in own {
                    // Branch-free: most tests fail, and unpredictably.
                    let mut m = 0;
                    for b in theirs {
                        hits[m] = b.id;
                        m += near(a, b) as usize;
                    }
                    out.extend(hits[..m].iter().map(|&j| ordered(a.id, j)));
                }
            }
        }
        out
    }
}

/// The chunks' pairs sorted by `(i, j)`: a counting sort by the first sphere (linear, where
/// a comparison sort of all pairs was a third of the broad phase), then each short row by
/// the second; the rows sorted and laid out in parallel, in fixed blocks of rows (the same
/// list on any number of threads).
fn sort_rows(n: usize, chunks: Vec<Vec<(u32, u32)>>) -> Vec<(u32, u32)> {
    let (start, second) = csr(n, chunks.iter().flatten().copied());
    drop(chunks);
    const ROWS: usize = 4096;
    let mut sorted = vec![(0u32, 0u32); second.len()];
    let mut blocks = Vec::with_capacity(n.div_ceil(ROWS));
    let mut rest = &mut sorted[..];
    for first in (0..n).step_by(ROWS) {
        let last = (first + ROWS).min(n);
        let len = (start[last] - start[first]) as usize;
        let (block, tail) = rest.split_at_mut(len);
        blocks.push((first..last, block));
        rest = tail;
    }
    blocks.into_par_iter().for_each(|(rows, block)| {
        let base = start[rows.start] as usize;
        for i in rows {
            let (a, b) = (start[i] as usize, start[i + 1] as usize);
            let out = &mut block[a - base..b - base];
            for (o, &j) in out.iter_mut().zip(&second[a..b]) {
                *o = (i as u32, j);
            }
            out.sort_unstable();
        }
    });
    sorted
}

/// The pairs `(i, j)` of [`candidate_pairs`] reordered by the partners' keys: each pair
/// with the smaller key first, the list sorted by `(key[i], key[j])`. Where the keys grow
/// with the index (spheres are laid out body after body in uid order, so in a world they do)
/// that is the order they already have.
pub fn in_key_order<K: Ord + Copy>(mut pairs: Vec<(u32, u32)>, key: &[K]) -> Vec<(u32, u32)> {
    if key.windows(2).all(|w| w[0] < w[1]) {
        return pairs;
    }
    for p in &mut pairs {
        if key[p.1 as usize] < key[p.0 as usize] {
            *p = (p.1, p.0);
        }
    }
    pairs.sort_unstable_by_key(|&(i, j)| (key[i as usize], key[j as usize]));
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute_force(p: &[Vector3<f64>], r: &[f64], body: &[u32], skin: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                let cut = r[i] + r[j] + skin;
                if body[i] != body[j] && (p[j] - p[i]).norm_squared() < cut * cut {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    /// Every pair the brute force finds, and no other, on clouds of mixed radii (dense,
    /// sparse, with far-flung outliers that coarsen the grid, and spheres in shared bodies).
    #[test]
    fn same_pairs_as_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..40 {
            let n = rng.random_range(2..600);
            let box_len = if case % 2 == 0 { 0.05 } else { 0.3 };
            let mut p: Vec<Vector3<f64>> = (0..n)
                .map(|_| {
                    Vector3::new(
                        rng.random_range(0.0..box_len),
                        rng.random_range(0.0..box_len),
                        rng.random_range(0.0..box_len),
                    )
                })
                .collect();
            if case % 5 == 0 {
                p[0] = Vector3::new(40.0, -3.0, 7.0);
            }
            let r: Vec<f64> = (0..n).map(|_| rng.random_range(0.001..0.004)).collect();
            let body: Vec<u32> = (0..n as u32).map(|i| i / (1 + case % 4)).collect();
            let skin = 0.0005;
            let got = candidate_pairs(&p, &r, &body, skin);
            assert_eq!(got, brute_force(&p, &r, &body, skin), "case {case}");
        }
    }

    /// Keys that grow with the index leave the order alone; others give the key order.
    #[test]
    fn key_order() {
        let pairs = vec![(0, 1), (0, 2), (1, 2)];
        assert_eq!(in_key_order(pairs.clone(), &[1u64, 5, 9]), pairs);
        // Keys 9, 5, 1: pair (1, 2) has keys (5, 1) -> (2, 1) first.
        assert_eq!(
            in_key_order(pairs, &[9u64, 5, 1]),
            vec![(2, 1), (2, 0), (1, 0)]
        );
    }
}
