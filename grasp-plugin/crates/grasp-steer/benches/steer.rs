//! End-to-end steering runs through the library API (weights load, prior conditioning, FK
//! steering, final evaluation and quality), FK and FK + LR, with the shipped weights.
//! `cargo bench -p grasp-steer --features bench --bench steer`; figures in docs/performance.md.

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::scene::builtin;
use grasp_steer::{Method, Steer2Grasp, SteerConfig};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("steer");
    g.sample_size(10);
    let single = Steer2Grasp::single(builtin::load("single_arm_shelf").unwrap())
        .method(Method::Fk)
        .config(SteerConfig {
            n: 50,
            ..SteerConfig::single_arm()
        });
    g.bench_function("single_arm_fk_n50", |b| b.iter(|| single.run(0).unwrap()));
    let single_lr = single.clone().method(Method::FkLr);
    g.bench_function("single_arm_fk_lr_n50", |b| {
        b.iter(|| single_lr.run(0).unwrap())
    });
    let dual = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
        .method(Method::Fk)
        .config(SteerConfig {
            n: 100,
            ..SteerConfig::dual_arm()
        });
    g.bench_function("dual_arm_fk_n100", |b| b.iter(|| dual.run(0).unwrap()));
    let dual_lr = dual.clone().method(Method::FkLr);
    g.bench_function("dual_arm_fk_lr_n100", |b| {
        b.iter(|| dual_lr.run(0).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
