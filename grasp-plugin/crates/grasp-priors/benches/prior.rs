//! Sampling cost of the shipped priors (their weights and configurations, local surface
//! features included):
//! - single arm: condition on a 1,024-point cloud (encoder once) and run 50 grasps through all
//!   10 DDPM steps (target < 100 ms);
//! - dual arm: 100 pairs through all 225 annealed Langevin steps (target < 2 s);
//!
//! The training step is measured in `grasp-train`'s `training` bench.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_priors::synthetic::box_dataset;
use grasp_priors::{DagDiffPrior, EpsNet, GraspGenPrior, ScoreNet, Weights};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn single_arm(c: &mut Criterion) {
    let (net, config) = Weights::Shipped.load::<EpsNet>().unwrap();
    let cloud = box_dataset(1, 1024, 4, 0).objects[0].cloud.clone();
    let mut rng = StdRng::seed_from_u64(0);
    c.bench_function("graspgen_50_grasps_10_steps_with_encoder", |b| {
        b.iter(|| {
            let prior = GraspGenPrior::new(&net, &config, &cloud).unwrap();
            black_box(prior.sample(50, &mut rng))
        })
    });
}

fn dual_arm(c: &mut Criterion) {
    let (net, config) = Weights::Shipped.load::<ScoreNet>().unwrap();
    let cloud = box_dataset(1, 1024, 4, 0).objects[0].cloud.clone();
    let mut rng = StdRng::seed_from_u64(0);
    let mut group = c.benchmark_group("dagdiff");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("dagdiff_100_pairs_225_steps", |b| {
        b.iter(|| {
            let prior = DagDiffPrior::new(&net, &config, &cloud).unwrap();
            black_box(prior.sample(100, &mut rng))
        })
    });
    group.finish();
}

criterion_group!(benches, single_arm, dual_arm);
criterion_main!(benches);
