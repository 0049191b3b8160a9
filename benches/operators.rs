//! Building the operator weights on 10⁴ and 10⁶ particles in 2D: correction matrices with the
//! corrected gradient, the coupled 2nd-order gradient + Laplacian, and the cubic Laplacian.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ryushi::neighbours::NeighbourSearch;
use ryushi::operators::{
    Conditioning, StencilInput, correction_matrices, gradient_corrected, laplacian_cubic,
    number_density_volumes, second_order,
};
use std::time::Duration;

mod common;

fn operator_weights(c: &mut Criterion) {
    let limits = Conditioning::default();
    for side in [100usize, 1000] {
        let (x, kernel) = common::cloud(side);
        let graph = NeighbourSearch::new(kernel.support_radius())
            .and_then(|s| s.build(&x))
            .expect("valid cloud");
        let volume = number_density_volumes(&graph, &kernel);
        let input = StencilInput::new(&graph, &kernel, &volume).expect("consistent input");
        let corr = correction_matrices(&input, limits.min_moment_singular_value);
        let second = second_order(&input, &corr, limits.max_second_order_condition);

        let mut group = c.benchmark_group("operator_weights_2d");
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(10));
        group.throughput(Throughput::Elements(x.len() as u64));
        let n = x.len();
        group.bench_function(BenchmarkId::new("corrected_gradient", n), |b| {
            b.iter(|| {
                let corr = correction_matrices(&input, limits.min_moment_singular_value);
                gradient_corrected(&input, &corr)
            })
        });
        group.bench_function(BenchmarkId::new("second_order", n), |b| {
            b.iter(|| second_order(&input, &corr, limits.max_second_order_condition))
        });
        group.bench_function(BenchmarkId::new("cubic_laplacian", n), |b| {
            b.iter(|| laplacian_cubic(&input, limits.max_cubic_condition, &second.laplacian))
        });
        group.finish();
    }
}

criterion_group!(benches, operator_weights);
criterion_main!(benches);
