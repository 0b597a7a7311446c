//! Sampling cost of the shipped priors (their weights and configurations, local surface
//! features included):
//! - single arm: condition on a 1,024-point cloud (encoder once) and run 50 grasps through all
//!   10 DDPM steps (target < 100 ms);
//! - dual arm: 100 pairs through all 225 annealed Langevin steps (target < 2 s);
//! - local surface features alone: the dual-arm prior's 7 control points (radius 4 cm) for
//!   200 poses around a 1,024-point box cloud, the work of one of its 225 steps.
//!
//! The training step is measured in `grasp-train`'s `training` bench.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_priors::synthetic::box_dataset;
use grasp_priors::{
    DagDiffPrior, EpsNet, GraspGenPrior, LocalFeatureConfig, LocalGeometry, ScoreNet, Weights,
};
use manifolds::{LieGroup, SE3, SO3};
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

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

fn local_features(c: &mut Criterion) {
    let cloud = box_dataset(1, 1024, 4, 0).objects[0].cloud.clone();
    let centre = cloud
        .iter()
        .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .sum::<Vector3<f64>>()
        / cloud.len() as f64;
    let config = LocalFeatureConfig::franka_hand(0.04);
    let mut rng = StdRng::seed_from_u64(0);
    // Gripper origins within 10 cm of the centre, approach axis towards it: most control
    // points land on or near the surface, as during sampling.
    let poses: Vec<SE3> = (0..200)
        .map(|_| {
            let rotation = SO3::exp(&Vector3::from_fn(|_, _| rng.random_range(-3.0..3.0)));
            let approach = rotation.act(&Vector3::z());
            SE3::new(rotation, centre - approach * rng.random_range(0.05..0.12))
        })
        .collect();
    c.bench_function("local_features_build_1024_points", |b| {
        b.iter(|| black_box(LocalGeometry::new(black_box(&cloud), &config).unwrap()))
    });
    let geo = LocalGeometry::new(&cloud, &config).unwrap();
    let mut out = Vec::with_capacity(200 * config.width());
    c.bench_function("local_features_200_poses_7_points", |b| {
        b.iter(|| {
            out.clear();
            for pose in &poses {
                geo.push_features(black_box(pose), &mut out);
            }
            black_box(out.len())
        })
    });
}

criterion_group!(benches, single_arm, dual_arm, local_features);
criterion_main!(benches);
