//! Hot-path costs of the group operations the SMC engine calls once per particle per step.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use manifolds::{LieGroup, Manifold, R3xSO3, SE3, SE3Space, SO3};
use nalgebra::{Vector3, Vector6};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn bench_lie(c: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(1);
    let xi = Vector6::new(0.3, -0.2, 0.5, 0.4, -1.1, 0.7);
    let phi = Vector3::new(0.4, -1.1, 0.7);
    let x = SE3::sample_uniform(&mut rng);
    let y = SE3::sample_uniform(&mut rng);
    let v = [0.01, -0.02, 0.03, 0.05, -0.04, 0.02];

    c.bench_function("se3_exp_log_round_trip", |b| {
        b.iter(|| SE3::exp(black_box(&xi)).log())
    });
    c.bench_function("se3_exp", |b| b.iter(|| SE3::exp(black_box(&xi))));
    c.bench_function("se3_log", |b| b.iter(|| black_box(&x).log()));
    c.bench_function("so3_exp", |b| b.iter(|| SO3::exp(black_box(&phi))));
    c.bench_function("se3_compose", |b| {
        b.iter(|| black_box(&x).compose(black_box(&y)))
    });
    c.bench_function("r3xso3_retract", |b| {
        b.iter(|| R3xSO3.retract(black_box(&x), black_box(&v)))
    });
    c.bench_function("se3_space_retract", |b| {
        b.iter(|| SE3Space.retract(black_box(&x), black_box(&v)))
    });
}

criterion_group!(benches, bench_lie);
criterion_main!(benches);
