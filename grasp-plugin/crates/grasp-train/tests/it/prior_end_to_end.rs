//! End to end on synthetic data: a briefly trained single-arm prior samples near the training
//! modes, and the SMC engine steers it.

use grasp_priors::synthetic::box_dataset;
use grasp_priors::{EpsNet, GraspGenConfig, GraspGenPrior, GraspGenState, PointNetConfig};
use grasp_train::train::{TrainConfig, train};
use manifolds::{LieGroup, SE3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::{Schedule, Smc, SmcConfig};

fn near(a: &SE3, b: &SE3) -> bool {
    (a.translation - b.translation).norm() < 0.03
        && (a.rotation.inverse() * b.rotation).angle() < 0.3
}

#[test]
fn trained_prior_samples_the_modes_and_can_be_steered() {
    // One object, so the three modes are known.
    let data = box_dataset(1, 512, 256, 11);
    let obj = &data.objects[0];
    let config = GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![32, 64],
        },
        time_features: 32,
        time_dim: 64,
        sample_dim: 64,
        head: vec![128, 128],
        ..Default::default()
    };
    let run = TrainConfig {
        seed: 1,
        epochs: std::env::var("E2E_EPOCHS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(40),
        steps_per_epoch: 40,
        objects_per_batch: 1,
        points_per_cloud: 128,
        grasps_per_object: 256,
        learning_rate: 2e-3,
        checkpoint_every: 40,
        progress: false,
        yaw_augmentation: false,
        cosine_decay: false,
        validation_batches: 0,
    };
    let dir = std::env::temp_dir().join(format!("steer2grasp-prior-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (net, _) = train::<EpsNet>(&data, &config, &run, &dir).unwrap();
    let prior = GraspGenPrior::new(&net, &config, &obj.cloud).unwrap();

    // The positive grasps sit on three modes (top, +x, −x): recover them from the data.
    let modes: Vec<SE3> = obj
        .grasps
        .iter()
        .zip(&obj.labels)
        .filter(|(_, l)| **l)
        .map(|(g, _)| *g)
        .collect();
    let samples = prior.sample(300, &mut StdRng::seed_from_u64(2));
    let mut et: Vec<f64> = samples
        .iter()
        .map(|s| {
            modes
                .iter()
                .map(|m| (s.translation - m.translation).norm())
                .fold(f64::MAX, f64::min)
        })
        .collect();
    let mut er: Vec<f64> = samples
        .iter()
        .map(|s| {
            modes
                .iter()
                .map(|m| (s.rotation.inverse() * m.rotation).angle())
                .fold(f64::MAX, f64::min)
        })
        .collect();
    et.sort_by(f64::total_cmp);
    er.sort_by(f64::total_cmp);
    eprintln!(
        "median nearest translation error {:.3} m, rotation {:.3} rad; q90 {:.3} {:.3}",
        et[150], er[150], et[270], er[270]
    );
    let hits = samples
        .iter()
        .filter(|s| modes.iter().any(|m| near(s, m)))
        .count();
    eprintln!("{hits}/300 samples near a training grasp");
    assert!(hits > 150, "{hits}/300 samples near a training grasp");

    // Steering: reward the −x side; the untilted prior puts about a third of its mass there.
    let side = |s: &SE3| s.translation.x < prior.frame().centroid.x - 0.02;
    let untilted = samples.iter().filter(|s| side(s)).count() as f64 / 300.0;
    let reward = |s: &GraspGenState| {
        if s.pose.translation.x < prior.frame().centroid.x - 0.02 {
            0.0
        } else {
            -5.0
        }
    };
    let out = Smc::new(
        &prior,
        &reward,
        SmcConfig::new(300, 0.5, Schedule::intermittent([8, 5, 2])),
    )
    .run(&mut StdRng::seed_from_u64(3))
    .unwrap();
    let w = out.log_weights.normalized();
    let steered: f64 = out
        .particles
        .iter()
        .zip(w.iter())
        .filter(|(p, _)| side(&p.pose))
        .map(|(_, w)| *w)
        .sum();
    eprintln!("mass on the −x side: prior {untilted:.2}, steered {steered:.2}");
    assert!(
        steered > untilted + 0.3,
        "prior {untilted}, steered {steered}"
    );
}

#[test]
fn trained_dual_arm_prior_samples_pairs_near_the_training_pairs() {
    use grasp_priors::{DagDiffConfig, DagDiffPrior, ScoreNet};
    let data = box_dataset(1, 512, 256, 12);
    let obj = &data.objects[0];
    let config = DagDiffConfig {
        pointnet: PointNetConfig {
            widths: vec![32, 64],
        },
        time_features: 16,
        time_dim: 32,
        sample_dim: 64,
        head: vec![128, 128],
        ..Default::default()
    };
    let run = TrainConfig {
        seed: 2,
        epochs: std::env::var("E2E_EPOCHS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(40),
        steps_per_epoch: 40,
        objects_per_batch: 1,
        points_per_cloud: 128,
        grasps_per_object: 256,
        learning_rate: 2e-3,
        checkpoint_every: 40,
        progress: false,
        yaw_augmentation: false,
        cosine_decay: false,
        validation_batches: 0,
    };
    let dir = std::env::temp_dir().join(format!(
        "steer2grasp-prior-e2e-pairs-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let (net, _) = train::<ScoreNet>(&data, &config, &run, &dir).unwrap();
    let prior = DagDiffPrior::new(&net, &config, &obj.cloud).unwrap();
    let samples = prior.sample(100, &mut StdRng::seed_from_u64(4));
    let hits = samples
        .iter()
        .filter(|s| {
            obj.pairs
                .iter()
                .any(|p| near(&s[0], &p[0]) && near(&s[1], &p[1]))
        })
        .count();
    let mut et: Vec<f64> = samples
        .iter()
        .map(|s| {
            obj.pairs
                .iter()
                .map(|p| {
                    (s[0].translation - p[0].translation)
                        .norm()
                        .max((s[1].translation - p[1].translation).norm())
                })
                .fold(f64::MAX, f64::min)
        })
        .collect();
    et.sort_by(f64::total_cmp);
    eprintln!(
        "{hits}/100 pairs near a training pair; median translation error {:.3} m",
        et[50]
    );
    assert!(hits > 50, "{hits}/100 pairs near a training pair");
}
