//! Sampling cost of the shipped priors (their weights and configurations, local surface
//! features included):
//! - single arm: condition on a 1,024-point cloud (encoder once) and run 50 grasps through all
//!   10 DDPM steps (target < 100 ms);
//! - dual arm: 100 pairs through all 225 annealed Langevin steps (target < 2 s);
//! - one training step of the single-arm ε-network (16 clouds × 1,024 points, 1,024 grasps).

use std::hint::black_box;
use std::time::Duration;

use burn::optim::{AdamConfig, GradientsParams};
use criterion::{Criterion, criterion_group, criterion_main};
use grasp_plugin::prior::batch::{BatchContent, BatchShape, GraspBatch};
use grasp_plugin::prior::checkpoint::LearnedModel;
use grasp_plugin::prior::synthetic::box_dataset;
use grasp_plugin::prior::{
    DagDiffPrior, EpsNet, GraspGenPrior, ScoreNet, Weights, training_device,
};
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

fn training_step(c: &mut Criterion) {
    let (_, config) = Weights::Shipped.load::<EpsNet>().unwrap();
    let data = box_dataset(16, 2048, 256, 1);
    let device = training_device();
    let mut model = EpsNet::new(&config, 0, &device).unwrap();
    let mut optim = AdamConfig::new().init();
    let mut rng = StdRng::seed_from_u64(0);
    let shape = BatchShape {
        objects: 16,
        points: 1024,
        grasps_per_object: 64,
        yaw_augmentation: false,
    };
    let mut group = c.benchmark_group("training");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("graspgen_train_step_16x1024pts_1024grasps", |b| {
        b.iter(|| {
            let batch = GraspBatch::sample(
                &data,
                BatchContent::Positives,
                shape,
                config.kappa,
                &mut rng,
            )
            .unwrap();
            let loss = model.batch_loss(&batch, &config, &mut rng, &device);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(1e-4, model.clone(), grads);
        })
    });
    group.finish();
}

criterion_group!(benches, single_arm, dual_arm, training_step);
criterion_main!(benches);
