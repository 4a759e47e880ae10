//! Broad phase: a uniform cell grid over the member spheres, giving every pair of spheres of
//! different bodies whose surfaces are closer than the Verlet skin. Cost is linear in the
//! number of spheres; the list stays valid until a sphere has moved half the skin.

use nalgebra::Vector3;
use rayon::prelude::*;

/// Spheres handled per parallel task; fixed, so the output order never depends on threads.
const CHUNK: usize = 1024;

/// Candidate pairs `(i, j)`, `i < j`, of spheres of different bodies with
/// `|p_i - p_j| < r_i + r_j + skin`.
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
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let (lo, hi) = position.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let extent = hi - lo;
    // Cells at least one cut-off wide; coarser if a few far-flung spheres would make the
    // grid much larger than the number of spheres.
    let mut h = 2.0 * r_max + skin;
    let cells_for =
        |h: f64| -> [usize; 3] { [0, 1, 2].map(|k| ((extent[k] / h).floor() as usize + 1).max(1)) };
    let mut dims = cells_for(h);
    while (dims[0] * dims[1] * dims[2]) > 8 * n + 1024 {
        h *= 1.5;
        dims = cells_for(h);
    }
    let cell_of = |p: &Vector3<f64>| -> [usize; 3] {
        [0, 1, 2].map(|k| (((p[k] - lo[k]) / h) as usize).min(dims[k] - 1))
    };
    let linear = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let n_cells = dims[0] * dims[1] * dims[2];

    // Counting sort of the spheres by cell.
    let cells: Vec<usize> = position.iter().map(|p| linear(cell_of(p))).collect();
    let mut start = vec![0u32; n_cells + 1];
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }

    let chunks: Vec<Vec<(u32, u32)>> = (0..n)
        .collect::<Vec<_>>()
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut out = Vec::with_capacity(chunk.len() * 4);
            for &i in chunk {
                let pi = position[i];
                let c = cell_of(&pi);
                for dz in -1i64..=1 {
                    let z = c[2] as i64 + dz;
                    if z < 0 || z >= dims[2] as i64 {
                        continue;
                    }
                    for dy in -1i64..=1 {
                        let y = c[1] as i64 + dy;
                        if y < 0 || y >= dims[1] as i64 {
                            continue;
                        }
                        for dx in -1i64..=1 {
                            let x = c[0] as i64 + dx;
                            if x < 0 || x >= dims[0] as i64 {
                                continue;
                            }
                            let cell = linear([x as usize, y as usize, z as usize]);
                            for &j in &sorted[start[cell] as usize..start[cell + 1] as usize] {
                                let j = j as usize;
                                if j <= i || body[j] == body[i] {
                                    continue;
                                }
                                let cut = radius[i] + radius[j] + skin;
                                if (position[j] - pi).norm_squared() < cut * cut {
                                    out.push((i as u32, j as u32));
                                }
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    chunks.concat()
}
