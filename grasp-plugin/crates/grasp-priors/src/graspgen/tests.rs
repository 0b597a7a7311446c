//! Unit tests of the parent module.

use super::*;

use crate::config::MAX_SAMPLE_FREQUENCIES;
use crate::inference_device;
use crate::local::LocalFeatureConfig;
use crate::synthetic::box_dataset;

/// The conditioned predictor splits the head's first layer; it must agree with the plain
/// forward pass over the concatenated embeddings.
fn split_first_layer_matches_forward(config: &GraspGenConfig) {
    let device = inference_device();
    let net = EpsNet::new(config, 3, &device).unwrap();
    let cloud = box_dataset(1, 256, 4, 0).objects[0].cloud.clone();
    let frame = ObjectFrame::of_cloud(&cloud, config.kappa).unwrap();
    let cond = ConditionedEpsNet::new(net.clone(), config, frame, &cloud, &device).unwrap();
    let mut rng = StdRng::seed_from_u64(5);
    let xs: Vec<Vector6<f64>> = (0..9)
        .map(|_| Vector6::from_fn(|_, _| StandardNormal.sample(&mut rng)))
        .collect();
    for t in [1, 4, config.schedule.num_steps] {
        let mut split = Vec::new();
        cond.predict_noise(t, &xs, &mut split);
        let whole = net.forward_head(
            config.head_at(t),
            net.encoder.forward(cloud_input(&frame, &cloud, &device)),
            sinusoidal_row(t as f64, config.time_features, &device),
            cond.input(cond.head_at(t), &xs),
        );
        for (a, b) in split.iter().zip(read_rows::<6>(whole)) {
            for d in 0..6 {
                assert!(
                    (a[d] - b[d]).abs() < 1e-4,
                    "level {t}, dim {d}: split {} vs forward {}",
                    a[d],
                    b[d]
                );
            }
        }
    }
}

#[test]
fn conditioned_predictor_matches_the_plain_forward_pass() {
    split_first_layer_matches_forward(&GraspGenConfig::default());
}

#[test]
fn conditioned_predictor_matches_with_one_hidden_layer_and_local_features() {
    let config = GraspGenConfig {
        head: vec![32],
        local: Some(LocalFeatureConfig::franka_hand(0.03)),
        ..GraspGenConfig::default()
    };
    split_first_layer_matches_forward(&config);
}

/// A small network with a fine head for levels 1–2 that reads local features.
fn with_a_fine_head(sample_frequencies: usize) -> GraspGenConfig {
    GraspGenConfig {
        head: vec![32, 32],
        sample_frequencies,
        fine_head: Some(FineHeadConfig {
            levels: 2,
            local: Some(LocalFeatureConfig::franka_hand(0.03)),
        }),
        ..GraspGenConfig::default()
    }
}

#[test]
fn conditioned_predictor_matches_with_a_fine_head() {
    split_first_layer_matches_forward(&with_a_fine_head(0));
}

#[test]
fn conditioned_predictor_matches_with_fourier_features_and_a_fine_head() {
    split_first_layer_matches_forward(&with_a_fine_head(3));
}

/// The Fourier features of a chart, at coordinates where every octave has a known value:
/// `x = 1/4` gives `sin(2^k π/4)` = √½, 1, 0, 0 and `cos` = √½, 0, −1, 1 for `k = 0..4`.
#[test]
fn fourier_features_have_their_closed_form_values_and_width() {
    let config = GraspGenConfig {
        sample_frequencies: 4,
        ..GraspGenConfig::default()
    };
    let frame = ObjectFrame::of_cloud(&box_dataset(1, 64, 2, 0).objects[0].cloud, 5.0).unwrap();
    let x = Vector6::from_fn(|d, _| if d == 2 { 0.25 } else { 0.0 });
    let mut out = Vec::new();
    push_sample_input(&frame, config.sample_frequencies, None, &x, &mut out);
    assert_eq!(out.len(), sample_width(&config, Head::Main));
    assert_eq!(out.len(), 6 + 12 * 4);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let (sin, cos) = ([h, 1.0, 0.0, 0.0], [h, 0.0, -1.0, 1.0]);
    for k in 0..4 {
        let at = 6 + 12 * k;
        for d in 0..6 {
            let (s, c) = if d == 2 { (sin[k], cos[k]) } else { (0.0, 1.0) };
            assert!(
                (out[at + d] - s).abs() < 1e-6,
                "sin, octave {k}, dim {d}: {}",
                out[at + d]
            );
            assert!(
                (out[at + 6 + d] - c).abs() < 1e-6,
                "cos, octave {k}, dim {d}: {}",
                out[at + 6 + d]
            );
        }
    }
    let too_many = GraspGenConfig {
        sample_frequencies: MAX_SAMPLE_FREQUENCIES + 1,
        ..GraspGenConfig::default()
    };
    let err = too_many.validate().unwrap_err().to_string();
    assert!(err.contains("sample_frequencies is 17"), "{err}");
}

/// The two heads of a network with a fine head are drawn independently, and each level
/// reaches the head it belongs to: at the levels of the fine head the conditioned predictor
/// differs from the main head's output, above them it equals it.
#[test]
fn levels_reach_their_own_head() {
    let device = inference_device();
    let fine_head = Some(FineHeadConfig {
        levels: 2,
        local: None,
    });
    let config = GraspGenConfig {
        head: vec![32, 32],
        fine_head,
        ..GraspGenConfig::default()
    };
    let net = EpsNet::new(&config, 3, &device).unwrap();
    let cloud = box_dataset(1, 256, 4, 0).objects[0].cloud.clone();
    let frame = ObjectFrame::of_cloud(&cloud, config.kappa).unwrap();
    let with_fine = ConditionedEpsNet::new(net.clone(), &config, frame, &cloud, &device).unwrap();
    let main_only = GraspGenConfig {
        fine_head: None,
        ..config.clone()
    };
    let without = ConditionedEpsNet::new(net, &main_only, frame, &cloud, &device).unwrap();
    let xs = vec![Vector6::from_fn(|d, _| 0.1 * d as f64 - 0.2); 3];
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for t in 1..=config.schedule.num_steps {
        with_fine.predict_noise(t, &xs, &mut a);
        without.predict_noise(t, &xs, &mut b);
        let gap = (a[0] - b[0]).norm();
        if t <= 2 {
            assert!(gap > 1e-3, "level {t} should use the fine head (gap {gap})");
        } else {
            assert!(gap < 1e-6, "level {t} should use the main head (gap {gap})");
        }
    }
}
