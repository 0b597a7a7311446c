//! Tiny training runs on synthetic data: the losses fall, runs resume exactly, files appear.

use std::path::PathBuf;
use std::time::Instant;

use grasp_priors::synthetic::box_dataset;
use grasp_priors::{
    Checkpoint, DagDiffConfig, Discriminator, DiscriminatorConfig, EpsNet, FineHeadConfig,
    GraspGenConfig, LocalFeatureConfig, PointNetConfig, SamplerStateConfig, ScoreNet,
};
use grasp_train::train::{TrainConfig, TrainReport, train, train_warm_started};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "steer2grasp-prior-train-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn small_graspgen() -> GraspGenConfig {
    GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![32, 64, 128],
        },
        time_features: 32,
        time_dim: 64,
        sample_dim: 64,
        head: vec![128, 128],
        ..Default::default()
    }
}

fn small_dagdiff() -> DagDiffConfig {
    DagDiffConfig {
        pointnet: PointNetConfig {
            widths: vec![32, 64],
        },
        time_features: 16,
        time_dim: 32,
        sample_dim: 64,
        head: vec![128, 128],
        ..Default::default()
    }
}

fn small_discriminator() -> DiscriminatorConfig {
    DiscriminatorConfig {
        pointnet: PointNetConfig {
            widths: vec![32, 64],
        },
        pose_dim: 64,
        head: vec![64, 64],
        kappa: 5.0,
        local: None,
    }
}

fn tiny_run(epochs: usize) -> TrainConfig {
    TrainConfig {
        seed: 7,
        epochs,
        steps_per_epoch: 20,
        objects_per_batch: 4,
        points_per_cloud: 128,
        grasps_per_object: 64,
        learning_rate: 2e-3,
        checkpoint_every: 1,
        progress: false,
        yaw_augmentation: false,
        cosine_decay: false,
        validation_batches: 0,
    }
}

/// Mean of the first five steps against the mean of the last epoch.
fn drop_ratio(report: &TrainReport) -> (f64, f64) {
    let first: f64 = report
        .history
        .iter()
        .take(5)
        .map(|s| s.loss as f64)
        .sum::<f64>()
        / 5.0;
    let last = *report.epoch_means().last().unwrap();
    (first, last)
}

#[test]
fn graspgen_loss_falls_and_the_run_files_appear() {
    let data = box_dataset(4, 512, 64, 1);
    let dir = scratch("graspgen");
    let started = Instant::now();
    let (_net, report) = train::<EpsNet>(&data, &small_graspgen(), &tiny_run(8), &dir).unwrap();
    let elapsed = started.elapsed().as_secs_f64();
    let (first, last) = drop_ratio(&report);
    eprintln!(
        "graspgen: loss {first:.3} → {last:.3}, {:.1} ms/step, {elapsed:.1} s",
        report.median_step_ms
    );
    assert!(last < 0.7 * first, "loss {first} → {last}");
    assert_eq!(report.history.len(), 160);
    for f in [
        "model.bpk",
        "model.json",
        "optimizer.bpk",
        "state.json",
        "loss.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("loss.csv")).unwrap();
    assert_eq!(csv.lines().count(), 161);
    assert!(csv.starts_with("epoch,step,loss\n"));
}

#[test]
fn discriminator_loss_falls() {
    let data = box_dataset(4, 512, 64, 2);
    let config = small_discriminator();
    let (net, report) =
        train::<Discriminator>(&data, &config, &tiny_run(8), &scratch("disc")).unwrap();
    let (first, last) = drop_ratio(&report);
    eprintln!(
        "discriminator: loss {first:.3} → {last:.3}, {:.1} ms/step",
        report.median_step_ms
    );
    assert!(last < 0.7 * first, "loss {first} → {last}");
    // Trained confidences separate successes from failures on the training object.
    let obj = &data.objects[0];
    let p = net.confidence(&config, &obj.cloud, &obj.grasps).unwrap();
    let mean = |want: bool| {
        let v: Vec<f64> = p
            .iter()
            .zip(&obj.labels)
            .filter(|(_, l)| **l == want)
            .map(|(p, _)| *p)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(
        mean(true) > mean(false) + 0.3,
        "{} vs {}",
        mean(true),
        mean(false)
    );
}

#[test]
fn dagdiff_score_matching_loss_falls() {
    let data = box_dataset(4, 512, 64, 3);
    let config = small_dagdiff();
    let (_net, report) =
        train::<ScoreNet>(&data, &config, &tiny_run(8), &scratch("dagdiff")).unwrap();
    let (first, last) = drop_ratio(&report);
    eprintln!(
        "dagdiff: loss {first:.3} → {last:.3}, {:.1} ms/step",
        report.median_step_ms
    );
    assert!(last < 0.7 * first, "loss {first} → {last}");
}

/// The networks with local surface features train too: the features are computed for the
/// noisy poses of every batch (after the yaw augmentation) and the losses fall.
#[test]
fn networks_with_local_features_train() {
    let data = box_dataset(4, 512, 64, 5);
    let local = Some(LocalFeatureConfig::franka_hand(0.03));
    let run = TrainConfig {
        yaw_augmentation: true,
        ..tiny_run(6)
    };
    let config = GraspGenConfig {
        local: local.clone(),
        ..small_graspgen()
    };
    let (_, report) = train::<EpsNet>(&data, &config, &run, &scratch("local-graspgen")).unwrap();
    let (first, last) = drop_ratio(&report);
    assert!(last < 0.7 * first, "graspgen loss {first} → {last}");
    let config = DagDiffConfig {
        local: local.clone(),
        ..small_dagdiff()
    };
    let (_, report) = train::<ScoreNet>(&data, &config, &run, &scratch("local-dagdiff")).unwrap();
    let (first, last) = drop_ratio(&report);
    assert!(last < 0.7 * first, "dagdiff loss {first} → {last}");
    let config = DiscriminatorConfig {
        local,
        ..small_discriminator()
    };
    let (_, report) = train::<Discriminator>(&data, &config, &run, &scratch("local-disc")).unwrap();
    let (first, last) = drop_ratio(&report);
    assert!(last < 0.7 * first, "discriminator loss {first} → {last}");
}

#[test]
fn a_resumed_run_matches_the_uninterrupted_one() {
    let data = box_dataset(3, 256, 32, 4);
    let config = GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        head: vec![32],
        time_dim: 16,
        sample_dim: 16,
        time_features: 8,
        ..Default::default()
    };
    let short = |epochs| TrainConfig {
        steps_per_epoch: 5,
        grasps_per_object: 16,
        points_per_cloud: 64,
        ..tiny_run(epochs)
    };
    let straight_dir = scratch("straight");
    let (_, straight) = train::<EpsNet>(&data, &config, &short(4), &straight_dir).unwrap();
    let resumed_dir = scratch("resumed");
    let (_, first) = train::<EpsNet>(&data, &config, &short(2), &resumed_dir).unwrap();
    assert_eq!(first.epochs_done, 2);
    let (_, second) = train::<EpsNet>(&data, &config, &short(4), &resumed_dir).unwrap();
    assert_eq!(second.start_epoch, 2);
    assert_eq!(second.epochs_done, 4);
    assert_eq!(second.history.len(), straight.history.len());
    for (a, b) in straight.history.iter().zip(&second.history) {
        assert_eq!((a.epoch, a.step), (b.epoch, b.step));
        assert!(
            (a.loss - b.loss).abs() <= 1e-5 * (1.0 + a.loss.abs()),
            "{a:?} vs {b:?}"
        );
    }
    // A training-only setting may change on resume (fine-tuning on sampler states); the run
    // goes on from its epoch and the stored configuration records the new setting.
    let fine_tune = GraspGenConfig {
        sampler_states: Some(SamplerStateConfig {
            levels: 2,
            fraction: 0.5,
        }),
        ..config.clone()
    };
    let (_, third) = train::<EpsNet>(&data, &fine_tune, &short(5), &resumed_dir).unwrap();
    assert_eq!((third.start_epoch, third.epochs_done), (4, 5));
    assert!(third.history.iter().all(|s| s.loss.is_finite()));
    let stored = std::fs::read_to_string(resumed_dir.join("model.json")).unwrap();
    assert!(stored.contains("sampler_states"), "{stored}");
    // Resuming a directory with another model configuration is refused.
    let other = GraspGenConfig {
        kappa: 4.0,
        ..config
    };
    assert!(train::<EpsNet>(&data, &other, &short(6), &resumed_dir).is_err());
}

/// A warm start begins from the given weights, not a fresh initialisation: the first loss of a
/// run started from a trained network is far below that of a fresh run, a GraspGen network grows
/// a fine head (copied, so the first loss is the trained network's own), and weights of another
/// architecture are refused with an error naming their file.
#[test]
fn a_warm_started_run_begins_where_its_weights_left_off() {
    let data = box_dataset(3, 256, 32, 4);
    let config = GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        head: vec![32, 32],
        time_dim: 16,
        sample_dim: 16,
        time_features: 8,
        ..Default::default()
    };
    let run = |epochs| TrainConfig {
        steps_per_epoch: 20,
        grasps_per_object: 32,
        points_per_cloud: 64,
        ..tiny_run(epochs)
    };
    let trained_dir = scratch("warm-trained");
    let (_, trained) = train::<EpsNet>(&data, &config, &run(8), &trained_dir).unwrap();
    let init = Checkpoint::at(trained_dir.join("model"));
    let mean_of_first_epoch = |r: &TrainReport| r.epoch_means()[0];

    let fine = GraspGenConfig {
        fine_head: Some(FineHeadConfig {
            levels: 2,
            local: Some(LocalFeatureConfig::franka_hand(0.03)),
        }),
        ..config.clone()
    };
    let warm_dir = scratch("warm-fine");
    let (_, warm) =
        train_warm_started::<EpsNet>(&data, None, &fine, &run(1), &warm_dir, &init).unwrap();
    let fresh_dir = scratch("warm-fresh");
    let (_, fresh) = train::<EpsNet>(&data, &fine, &run(1), &fresh_dir).unwrap();
    let (start, last_trained, cold) = (
        mean_of_first_epoch(&warm),
        *trained.epoch_means().last().unwrap(),
        mean_of_first_epoch(&fresh),
    );
    assert!(
        start < 0.5 * cold,
        "warm start {start} should sit far below a fresh start {cold}"
    );
    assert!(
        start < 1.5 * last_trained,
        "warm start {start} should continue from the trained loss {last_trained}"
    );
    let stored = std::fs::read_to_string(warm_dir.join("model.json")).unwrap();
    assert!(stored.contains("fine_head"), "{stored}");

    let other = GraspGenConfig {
        head: vec![16],
        ..config
    };
    let err =
        train_warm_started::<EpsNet>(&data, None, &other, &run(1), &scratch("warm-other"), &init)
            .unwrap_err();
    assert!(err.to_string().contains("model.json"), "{err}");
}

#[test]
fn zero_epochs_are_refused() {
    let data = box_dataset(2, 256, 32, 3);
    let dir = scratch("zero-epochs");
    let err = train::<EpsNet>(&data, &small_graspgen(), &tiny_run(0), &dir)
        .map(|(_, report)| report.history.len())
        .unwrap_err()
        .to_string();
    assert!(err.contains("epochs must be at least 1"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn objects_per_batch_is_capped_at_the_dataset_and_results_stay_unchanged() {
    // Four objects: asking for a billion per batch trains exactly as asking for all four (it
    // used to allocate the billion slots); every value up to the data set's size is untouched.
    let data = box_dataset(4, 256, 32, 4);
    let history = |objects_per_batch: usize| {
        let dir = scratch(&format!("cap-{objects_per_batch}"));
        let run = TrainConfig {
            steps_per_epoch: 3,
            objects_per_batch,
            ..tiny_run(1)
        };
        let (_, report) = train::<EpsNet>(&data, &small_graspgen(), &run, &dir).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        report.history
    };
    // As in the resume test, equal runs agree to float rounding of the parallel kernels.
    let same = |a: &[grasp_train::train::StepLoss], b: &[grasp_train::train::StepLoss]| {
        a.len() == b.len()
            && a.iter().zip(b).all(|(a, b)| {
                (a.epoch, a.step) == (b.epoch, b.step)
                    && (a.loss - b.loss).abs() <= 1e-5 * (1.0 + a.loss.abs())
            })
    };
    let all = history(4);
    assert_eq!(all.len(), 3);
    let capped = history(1_000_000_000);
    assert!(same(&capped, &all), "{capped:?} vs {all:?}");
    let fewer = history(3);
    assert!(
        !same(&fewer, &all),
        "values below the data set's size keep their meaning"
    );
}

/// A run resumed with another learning rate or steps per epoch used to mix the two settings;
/// the library refuses it now, naming every changed setting with its old and new value. A
/// longer run (more epochs) still resumes.
#[test]
fn a_resume_with_other_training_settings_is_refused_by_name() {
    let data = box_dataset(2, 256, 32, 3);
    let dir = scratch("resume-changed");
    let config = GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![8, 16],
        },
        head: vec![16],
        time_dim: 8,
        sample_dim: 8,
        time_features: 4,
        ..Default::default()
    };
    let run = |epochs, lr, steps| TrainConfig {
        steps_per_epoch: steps,
        learning_rate: lr,
        grasps_per_object: 8,
        points_per_cloud: 32,
        ..tiny_run(epochs)
    };
    train::<EpsNet>(&data, &config, &run(1, 2e-3, 2), &dir).unwrap();
    let err = train::<EpsNet>(&data, &config, &run(2, 1e-3, 3), &dir)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("learning_rate: was 0.002, now 0.001")
            && err.contains("steps_per_epoch: was 2, now 3"),
        "{err}"
    );
    let (_, longer) = train::<EpsNet>(&data, &config, &run(2, 2e-3, 2), &dir).unwrap();
    assert_eq!((longer.start_epoch, longer.epochs_done), (1, 2));
    std::fs::remove_dir_all(&dir).ok();
}
