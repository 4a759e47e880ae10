//! The figures of the measurement note: the sub-volume void ratio against C and N_mc on one
//! packed sample (mean and spread over Monte Carlo seeds), and the tetrahedra method's
//! speed-up on 1 and 2 threads.
//!
//!     cargo run --release --example measure_figures [STATE.json]
//!
//! With a state file (e.g. a settled box from `aor-campaign simulate --wall-travel 0
//! --save-state box.json`), its grains are the sample; without, a synthetic FCC packing.

#[path = "../tests/common/mod.rs"]
mod common;

use aor_campaign::measure::{
    SubVolumeShape, reference_void_ratio, subvolume_void_ratio, tetrahedra_void_ratio,
};
use std::time::Instant;

const SEEDS: u64 = 20;

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1).max(1) as f64;
    (m, var.sqrt())
}

fn main() {
    let bodies = match std::env::args().nth(1) {
        Some(path) => {
            aor_campaign::measure::read_state(std::path::Path::new(&path))
                .expect("a readable state file")
                .bodies
        }
        // 6 FCC cells of tetra clumps, 9.5 mm apart, random orientations: about 860 grains.
        None => common::packed_clumps(6, 0.0095, 1),
    };
    println!(
        "sample: {} tetra clumps, reference e = {:.4}",
        bodies.len(),
        reference_void_ratio(&bodies).unwrap()
    );
    let tet = tetrahedra_void_ratio(&bodies, 1000, 1).unwrap();
    println!(
        "tetrahedra method (N_mc 1000): e = {:.4} +- {:.4}",
        tet.void_ratio, tet.void_ratio_mc_std
    );
    println!();
    println!("| C | N_mc = 10 | N_mc = 100 | N_mc = 1000 |");
    println!("|---|---|---|---|");
    for c in [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0] {
        let mut row = format!("| {c:.2} |");
        for n_mc in [10, 100, 1000] {
            let e: Vec<f64> = (0..SEEDS)
                .filter_map(|seed| {
                    subvolume_void_ratio(&bodies, SubVolumeShape::Box, c, n_mc, seed).ok()
                })
                .map(|r| r.void_ratio)
                .collect();
            let failed = SEEDS as usize - e.len();
            let (m, sd) = mean_sd(&e);
            let note = if failed > 0 {
                format!(" ({failed} seeds: no solid)")
            } else {
                String::new()
            };
            row += &format!(" {m:.4} ± {sd:.4}{note} |");
        }
        println!("{row}");
    }
    println!();
    println!("(mean ± standard deviation over {SEEDS} Monte Carlo seeds)");
    println!();
    let big = common::packed_clumps(9, 0.0095, 2);
    for n_mc in [100, 1000] {
        let mut times = Vec::new();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let best = (0..3)
                .map(|_| {
                    let t = Instant::now();
                    let r = pool.install(|| tetrahedra_void_ratio(&big, n_mc, 7).unwrap());
                    (t.elapsed().as_secs_f64(), r.void_ratio, r.n_tetrahedra)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap();
            println!(
                "tetrahedra, {} grains, {} tetrahedra, N_mc {n_mc}, {threads} thread(s): {:.3} s (best of 3), e = {:.6}",
                big.len(),
                best.2,
                best.0,
                best.1
            );
            times.push(best.0);
        }
        println!(
            "speed-up 1 -> 2 threads, N_mc {n_mc}: {:.2}",
            times[0] / times[1]
        );
    }
}
