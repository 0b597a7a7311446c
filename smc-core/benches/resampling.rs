//! Normalising log-weights and resampling, for every scheme at N = 100, 10⁴, 10⁶.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use smc_core::{LogWeights, Resampler, Scheme};

fn log_weights(n: usize) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(1);
    (0..n).map(|_| -5.0 * rng.random::<f64>()).collect()
}

fn normalise_and_resample(c: &mut Criterion) {
    let mut group = c.benchmark_group("normalise+resample");
    for n in [100usize, 10_000, 1_000_000] {
        let raw = log_weights(n);
        group.throughput(Throughput::Elements(n as u64));
        if n >= 1_000_000 {
            group.sample_size(20);
        }
        for scheme in Scheme::ALL {
            group.bench_with_input(BenchmarkId::new(scheme.name(), n), &n, |b, &n| {
                let mut rng = StdRng::seed_from_u64(2);
                let mut ancestors = Vec::with_capacity(n);
                let mut spare = LogWeights::uniform(n);
                b.iter(|| {
                    let w = LogWeights::from_log_unnormalized_in(
                        black_box(&raw),
                        std::mem::replace(&mut spare, LogWeights::uniform(0)),
                    );
                    scheme.resample(&w, n, &mut rng, &mut ancestors);
                    spare = w;
                    black_box(ancestors.len())
                });
            });
        }
    }
    group.finish();
}

fn normalise_only(c: &mut Criterion) {
    let n = 1_000_000;
    let raw = log_weights(n);
    let mut group = c.benchmark_group("normalise");
    group.sample_size(20);
    group.bench_function(BenchmarkId::from_parameter(n), |b| {
        let mut spare = LogWeights::uniform(n);
        b.iter(|| {
            let w = LogWeights::from_log_unnormalized_in(
                black_box(&raw),
                std::mem::replace(&mut spare, LogWeights::uniform(0)),
            );
            let ess = w.ess();
            spare = w;
            black_box(ess)
        });
    });
    group.finish();
}

criterion_group!(benches, normalise_and_resample, normalise_only);
criterion_main!(benches);
