//! Neighbour search (cell list, counting sort, CSR graph) on 10⁴ and 10⁶ particles in 2D.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ryushi::neighbours::NeighbourSearch;
use std::time::Duration;

mod common;

fn neighbour_search(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbour_search_2d");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for side in [100usize, 1000] {
        let (x, kernel) = common::cloud(side);
        let search = NeighbourSearch::new(kernel.support_radius()).expect("valid radius");
        group.throughput(Throughput::Elements(x.len() as u64));
        // Per time step a simulation rebuilds the graph in place (allocations reused).
        let mut graph = search.build(&x).expect("finite positions");
        group.bench_with_input(BenchmarkId::new("rebuild", x.len()), &x, |b, x| {
            b.iter(|| search.rebuild(x, &mut graph).expect("finite positions"))
        });
        // A first build also allocates and first-touches the pair arrays.
        group.bench_with_input(BenchmarkId::new("build", x.len()), &x, |b, x| {
            b.iter(|| search.build(x).expect("finite positions"))
        });
    }
    group.finish();
}

criterion_group!(benches, neighbour_search);
criterion_main!(benches);
