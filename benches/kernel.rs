//! `cargo bench`: time steps of a dense settled packing of the study's grain.
//! The full figures (2,000 and 20,000 grains, 1 and 2 threads) come from
//! `aor-campaign bench kernel`, which prints sphere-steps per second.

use aor_campaign::bench::dense_packing;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn dense_packing_steps(c: &mut Criterion) {
    let mut world =
        dense_packing(2000, 1, Default::default(), |_, _, _| {}).expect("settling is stable");
    let spheres = world.spheres().len() as u64;
    let mut group = c.benchmark_group("dense-packing");
    group.sample_size(10);
    // Throughput in elements = sphere-steps: criterion prints elements per second.
    group.throughput(Throughput::Elements(spheres * 100));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        group.bench_function(format!("2000-grains-100-steps-{threads}-threads"), |b| {
            b.iter(|| pool.install(|| world.run(100).expect("stable")))
        });
    }
    group.finish();
}

criterion_group!(benches, dense_packing_steps);
criterion_main!(benches);
