//! Cost of one training step of the single-arm ε-network (16 clouds × 1,024 points, 1,024
//! grasps, Adam), with the shipped configuration.

use std::time::Duration;

use burn::optim::{AdamConfig, GradientsParams};
use criterion::{Criterion, criterion_group, criterion_main};
use grasp_priors::batch::{BatchContent, BatchShape, GraspBatch};
use grasp_priors::synthetic::box_dataset;
use grasp_priors::{EpsNet, Weights, training_device};
use grasp_train::loss::TrainingLoss;
use rand::SeedableRng;
use rand::rngs::StdRng;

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

criterion_group!(benches, training_step);
criterion_main!(benches);
