//! Shapes, determinism and input validation of the networks and the priors built on them.

use grasp_priors::synthetic::box_dataset;
use grasp_priors::{
    DagDiffConfig, DagDiffPrior, Discriminator, DiscriminatorConfig, EpsNet, GraspGenConfig,
    GraspGenPrior, PointNetConfig, PriorError, ScoreNet, inference_device,
};
use rand::SeedableRng;
use rand::rngs::StdRng;
use smc_core::Prior;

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

fn cloud() -> Vec<[f32; 3]> {
    box_dataset(1, 256, 8, 1).objects[0].cloud.clone()
}

#[test]
fn graspgen_prior_shapes_and_seed_determinism() {
    let config = small_graspgen();
    let net = EpsNet::new(&config, 11, &inference_device()).unwrap();
    let prior = GraspGenPrior::new(&net, &config, &cloud()).unwrap();
    assert_eq!(prior.num_steps(), 10);
    let a = prior.sample(20, &mut StdRng::seed_from_u64(1));
    let b = prior.sample(20, &mut StdRng::seed_from_u64(1));
    let c = prior.sample(20, &mut StdRng::seed_from_u64(2));
    assert_eq!(a.len(), 20);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.translation, y.translation);
        assert_eq!(x.rotation.to_matrix(), y.rotation.to_matrix());
    }
    assert!(
        a.iter()
            .zip(&c)
            .any(|(x, y)| (x.translation - y.translation).norm() > 1e-6)
    );
    // Clipped chart ⇒ translations within √3/κ of the centroid.
    let centroid = prior.frame().centroid;
    for x in &a {
        assert!((x.translation - centroid).norm() <= 3f64.sqrt() / config.kappa + 1e-9);
    }
    // Two networks from the same seed are the same network.
    let net2 = EpsNet::new(&config, 11, &inference_device()).unwrap();
    let prior2 = GraspGenPrior::new(&net2, &config, &cloud()).unwrap();
    let d = prior2.sample(20, &mut StdRng::seed_from_u64(1));
    assert!(
        a.iter()
            .zip(&d)
            .all(|(x, y)| (x.translation - y.translation).norm() < 1e-12)
    );
    // Denoise keeps the population size and the chart box.
    let states = prior.init(7, &mut StdRng::seed_from_u64(9));
    let mut out = Vec::new();
    prior.denoise(6, &states, &mut out);
    assert_eq!(out.len(), 7);
    assert!(out.iter().all(|s| s.chart.iter().all(|v| v.abs() <= 1.0)));
}

#[test]
fn priors_refuse_bad_clouds_and_configs() {
    let config = small_graspgen();
    let net = EpsNet::new(&config, 0, &inference_device()).unwrap();
    assert!(matches!(
        GraspGenPrior::new(&net, &config, &[]),
        Err(PriorError::InvalidCloud(_))
    ));
    assert!(matches!(
        GraspGenPrior::new(&net, &config, &[[0.0, f32::NAN, 0.0]]),
        Err(PriorError::InvalidCloud(_))
    ));
    let bad = GraspGenConfig {
        kappa: 0.0,
        ..small_graspgen()
    };
    assert!(matches!(
        EpsNet::new(&bad, 0, &inference_device()),
        Err(PriorError::InvalidConfig(_))
    ));
    let bad = DagDiffConfig {
        sigma_min: 2.0,
        ..Default::default()
    };
    assert!(matches!(
        ScoreNet::new(&bad, 0, &inference_device()),
        Err(PriorError::InvalidConfig(_))
    ));
}

#[test]
fn discriminator_confidences_are_probabilities_and_deterministic() {
    let config = DiscriminatorConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        pose_dim: 16,
        head: vec![32],
        kappa: 5.0,
        local: None,
    };
    let data = box_dataset(1, 128, 12, 2);
    let net = Discriminator::new(&config, 3, &inference_device()).unwrap();
    let obj = &data.objects[0];
    let p = net.confidence(&config, &obj.cloud, &obj.grasps).unwrap();
    let q = Discriminator::new(&config, 3, &inference_device())
        .unwrap()
        .confidence(&config, &obj.cloud, &obj.grasps)
        .unwrap();
    assert_eq!(p.len(), 12);
    assert!(p.iter().all(|v| (0.0..=1.0).contains(v)));
    assert_eq!(p, q);
    assert!(net.confidence(&config, &obj.cloud, &[]).unwrap().is_empty());
}

#[test]
fn dagdiff_prior_shapes_and_seed_determinism() {
    let config = DagDiffConfig {
        pointnet: PointNetConfig {
            widths: vec![16, 32],
        },
        head: vec![32],
        sample_dim: 32,
        time_dim: 16,
        time_features: 8,
        langevin_steps: 20,
        noise_free_steps: 5,
        ..Default::default()
    };
    let net = ScoreNet::new(&config, 5, &inference_device()).unwrap();
    let prior = DagDiffPrior::new(&net, &config, &cloud()).unwrap();
    assert_eq!(prior.num_steps(), 25);
    let a = prior.sample(10, &mut StdRng::seed_from_u64(3));
    let b = prior.sample(10, &mut StdRng::seed_from_u64(3));
    assert_eq!(a.len(), 10);
    for (x, y) in a.iter().zip(&b) {
        for k in 0..2 {
            assert_eq!(x[k].translation, y[k].translation);
            assert!(x[k].translation.iter().all(|v| v.is_finite()));
        }
    }
    let mut out = Vec::new();
    prior.denoise(12, &a, &mut out);
    assert_eq!(out.len(), 10);
    assert!(prior.noise_scale(25) > prior.noise_scale(1));
}
