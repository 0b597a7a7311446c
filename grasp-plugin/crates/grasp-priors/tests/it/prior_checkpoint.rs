//! Checkpoints: save → load is exact, and bad weight files give errors naming the file.

use std::path::PathBuf;

use grasp_priors::checkpoint::load_weights;
use grasp_priors::synthetic::box_dataset;
use grasp_priors::{
    Checkpoint, DagDiffConfig, DagDiffPrior, Discriminator, DiscriminatorConfig, EpsNet,
    GraspGenConfig, GraspGenPrior, LocalFeatureConfig, PointNetConfig, PriorError, ScoreNet,
    inference_device,
};
use rand::SeedableRng;
use rand::rngs::StdRng;

fn small_graspgen() -> GraspGenConfig {
    GraspGenConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32, 64],
        },
        time_features: 16,
        time_dim: 32,
        sample_dim: 32,
        head: vec![64, 64],
        ..Default::default()
    }
}

fn small_discriminator() -> DiscriminatorConfig {
    DiscriminatorConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        pose_dim: 16,
        head: vec![32],
        kappa: 5.0,
        local: None,
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "steer2grasp-prior-ckpt-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mentions(err: &PriorError, path: &std::path::Path) -> bool {
    err.to_string().contains(&path.display().to_string())
}

#[test]
fn save_then_load_gives_identical_samples() {
    let dir = scratch("roundtrip");
    let config = small_graspgen();
    let cloud = box_dataset(1, 200, 4, 8).objects[0].cloud.clone();
    let net = EpsNet::new(&config, 21, &inference_device()).unwrap();
    let ckpt = Checkpoint::at(dir.join("graspgen"));
    ckpt.save(&net, &config).unwrap();
    let (loaded, loaded_config): (EpsNet, GraspGenConfig) = ckpt.load(&inference_device()).unwrap();
    assert_eq!(loaded_config, config);
    let a = GraspGenPrior::new(&net, &config, &cloud)
        .unwrap()
        .sample(16, &mut StdRng::seed_from_u64(0));
    let b = GraspGenPrior::new(&loaded, &config, &cloud)
        .unwrap()
        .sample(16, &mut StdRng::seed_from_u64(0));
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.translation, y.translation);
    }
    // A differently seeded network really differs, so the equality above is not vacuous.
    let other = EpsNet::new(&config, 22, &inference_device()).unwrap();
    let c = GraspGenPrior::new(&other, &config, &cloud)
        .unwrap()
        .sample(16, &mut StdRng::seed_from_u64(0));
    assert!(
        a.iter()
            .zip(&c)
            .any(|(x, y)| x.translation != y.translation)
    );

    // The same for the dual-arm network and the discriminator, both with local surface features
    // (their configuration must survive the round trip too).
    let dconfig = DagDiffConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        head: vec![32],
        langevin_steps: 10,
        noise_free_steps: 2,
        local: Some(LocalFeatureConfig::franka_hand(0.04)),
        ..Default::default()
    };
    let score = ScoreNet::new(&dconfig, 4, &inference_device()).unwrap();
    let dckpt = Checkpoint::at(dir.join("dagdiff"));
    dckpt.save(&score, &dconfig).unwrap();
    let (score2, dconfig2): (ScoreNet, DagDiffConfig) = dckpt.load(&inference_device()).unwrap();
    assert_eq!(dconfig2, dconfig);
    let p = DagDiffPrior::new(&score, &dconfig, &cloud)
        .unwrap()
        .sample(4, &mut StdRng::seed_from_u64(1));
    let q = DagDiffPrior::new(&score2, &dconfig, &cloud)
        .unwrap()
        .sample(4, &mut StdRng::seed_from_u64(1));
    assert!(
        p.iter()
            .zip(&q)
            .all(|(x, y)| x[0].translation == y[0].translation
                && x[1].translation == y[1].translation)
    );

    let dcfg = DiscriminatorConfig {
        local: Some(LocalFeatureConfig::franka_hand(0.03)),
        ..small_discriminator()
    };
    let disc = Discriminator::new(&dcfg, 5, &inference_device()).unwrap();
    let xckpt = Checkpoint::at(dir.join("disc"));
    xckpt.save(&disc, &dcfg).unwrap();
    let (disc2, _): (Discriminator, DiscriminatorConfig) = xckpt.load(&inference_device()).unwrap();
    let grasps = box_dataset(1, 10, 6, 3).objects[0].grasps.clone();
    assert_eq!(
        disc.confidence(&dcfg, &cloud, &grasps).unwrap(),
        disc2.confidence(&dcfg, &cloud, &grasps).unwrap()
    );
}

#[test]
fn missing_files_are_named() {
    let dir = scratch("missing");
    let ckpt = Checkpoint::at(dir.join("nothing"));
    let err = ckpt.load::<EpsNet>(&inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Io { .. }) && mentions(&err, &ckpt.meta),
        "{err}"
    );
    // Metadata present, weights missing.
    let config = small_graspgen();
    let net = EpsNet::new(&config, 0, &inference_device()).unwrap();
    ckpt.save(&net, &config).unwrap();
    std::fs::remove_file(&ckpt.weights).unwrap();
    let err = ckpt.load::<EpsNet>(&inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Io { .. }) && mentions(&err, &ckpt.weights),
        "{err}"
    );
}

#[test]
fn mismatched_weight_files_are_refused_with_the_file_named() {
    let dir = scratch("mismatch");
    let config = small_graspgen();
    let net = EpsNet::new(&config, 0, &inference_device()).unwrap();
    let ckpt = Checkpoint::at(dir.join("graspgen"));
    ckpt.save(&net, &config).unwrap();

    // Wrong architecture: same model kind, other widths.
    let wider = GraspGenConfig {
        head: vec![64, 32],
        ..small_graspgen()
    };
    let err = load_weights::<EpsNet>(&ckpt.weights, &wider, &inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Mismatch { .. }) && mentions(&err, &ckpt.weights),
        "{err}"
    );

    // The other prior's file, through its description …
    let dcfg = DiscriminatorConfig {
        local: Some(LocalFeatureConfig::franka_hand(0.03)),
        ..small_discriminator()
    };
    let disc = Discriminator::new(&dcfg, 0, &inference_device()).unwrap();
    let dckpt = Checkpoint::at(dir.join("disc"));
    dckpt.save(&disc, &dcfg).unwrap();
    let err = dckpt.load::<EpsNet>(&inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Mismatch { .. }) && mentions(&err, &dckpt.meta),
        "{err}"
    );
    assert!(err.to_string().contains("discriminator"), "{err}");
    // … and as a bare weight file.
    let err = load_weights::<EpsNet>(&dckpt.weights, &config, &inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Mismatch { .. }) && mentions(&err, &dckpt.weights),
        "{err}"
    );

    // A description whose configuration is unusable.
    let text = std::fs::read_to_string(&ckpt.meta)
        .unwrap()
        .replace("\"kappa\": 5.0", "\"kappa\": -1.0");
    assert!(text.contains("-1.0"));
    std::fs::write(&ckpt.meta, text).unwrap();
    let err = ckpt.load::<EpsNet>(&inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Mismatch { .. }) && mentions(&err, &ckpt.meta),
        "{err}"
    );

    // A corrupt file.
    let junk = dir.join("junk.bpk");
    std::fs::write(&junk, b"definitely not a burnpack file").unwrap();
    let err = load_weights::<EpsNet>(&junk, &config, &inference_device()).unwrap_err();
    assert!(
        matches!(err, PriorError::Mismatch { .. }) && mentions(&err, &junk),
        "{err}"
    );
}

#[test]
fn default_size_weight_files_are_small_enough_to_ship() {
    let dir = scratch("size");
    let limit = 25 * 1024 * 1024;
    let g = GraspGenConfig::default();
    let c = Checkpoint::at(dir.join("g"));
    c.save(&EpsNet::new(&g, 0, &inference_device()).unwrap(), &g)
        .unwrap();
    let d = DagDiffConfig::default();
    let c2 = Checkpoint::at(dir.join("d"));
    c2.save(&ScoreNet::new(&d, 0, &inference_device()).unwrap(), &d)
        .unwrap();
    let x = DiscriminatorConfig::default();
    let c3 = Checkpoint::at(dir.join("x"));
    c3.save(&Discriminator::new(&x, 0, &inference_device()).unwrap(), &x)
        .unwrap();
    for ck in [c, c2, c3] {
        let len = std::fs::metadata(&ck.weights).unwrap().len();
        assert!(
            len > 10_000 && len < limit,
            "{}: {len} bytes",
            ck.weights.display()
        );
    }
}
