//! The ε-prediction loss of the single-arm GraspGen-style network (paper Sec. III, Eq. 1a: the
//! network learns the noise whose Tweedie estimate the DDPM sampler and the steering use).
//!
//! May depend on the network's public parts ([`grasp_priors::EpsNet`], its layers and
//! schedule); the model file itself knows nothing about training.

use burn::prelude::*;
use burn::tensor::activation::silu;
use nalgebra::Vector6;
use rand::RngExt;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

use grasp_core::weighted::draw_index;
use grasp_priors::batch::GraspBatch;
use grasp_priors::config::{GraspGenConfig, Head};
use grasp_priors::graspgen::{EpsNet, push_sample_input, sample_width};
use grasp_priors::layers::{matrix, repeat_rows, sinusoidal_rows};
use grasp_priors::local::LocalGeometry;
use grasp_priors::oracle::EmpiricalNoise;
use grasp_priors::sampler_states::sampler_state;
use grasp_priors::schedule::DdpmSchedule;

/// The ε-prediction loss on a batch: for each grasp a level `t ~ U{1..T}` (or drawn by
/// [`GraspGenConfig::level_weights`]) and noise
/// `ε ~ N(0, I)`, `x_t = √ᾱ_t x0 + √(1−ᾱ_t) ε` per dimension, loss `mean ‖ε̂ − ε‖²`
/// (each dimension's term weighted by [`GraspGenConfig::min_snr_gamma`] and
/// [`GraspGenConfig::rotation_weights`] when set).
/// With [`GraspGenConfig::sampler_states`], that fraction of the examples drawn at its
/// levels is a sampler state with its exact-denoiser target instead
/// ([`grasp_priors::sampler_states`]). With a fine head each example goes through the head of its
/// level only.
pub fn eps_loss(
    net: &EpsNet,
    batch: &GraspBatch,
    config: &GraspGenConfig,
    schedule: &DdpmSchedule,
    rng: &mut StdRng,
    device: &Device,
) -> Tensor<1> {
    let n = batch.grasps.len();
    let locals = [
        LocalGeometry::for_batch(batch, config.local_of(Head::Main)),
        LocalGeometry::for_batch(batch, config.local_of(Head::Fine)),
    ];
    let mut rows = [HeadRows::default(), HeadRows::default()];
    let denoisers = sampler_state_denoisers(batch, config, schedule);
    for (i, pose) in batch.grasps.iter().enumerate() {
        let object = i / batch.grasps_per_object;
        let frame = &batch.frames[object];
        let x0 = frame.encode(pose);
        let t = draw_level(config.level_weights.as_deref(), schedule.num_steps(), rng);
        let head = config.head_at(t) as usize;
        let out = &mut rows[head];
        let exact = denoisers.get(object).and_then(Option::as_ref);
        let noisy = match (&config.sampler_states, exact) {
            (Some(states), Some(exact))
                if t <= states.levels && rng.random_bool(states.fraction) =>
            {
                let (state, target) = sampler_state(&x0, t, exact, schedule, rng);
                out.eps.extend(target.iter().map(|&e| e as f32));
                state
            }
            _ => {
                let e = Vector6::from_fn(|_, _| StandardNormal.sample(&mut *rng));
                out.eps.extend(e.iter().map(|&v| v as f32));
                schedule.noised(t, &x0, &e)
            }
        };
        push_sample_input(
            frame,
            config.sample_frequencies,
            locals[head][object].as_ref(),
            &noisy,
            &mut out.xt,
        );
        if let Some(weights) = loss_weights(schedule, t, config) {
            out.weights.extend(weights);
        }
        out.levels.push(t as f64);
        out.objects.push(object);
    }
    // Training the fine head alone: the shared parts run without parameter gradients, so
    // autodiff records nothing upstream of the fine head. (Detaching their outputs instead
    // would leave the recorded encoder graph unreachable from the loss and never freed.)
    let frozen = config.fine_head_only;
    let object = if frozen {
        net.encoder
            .clone()
            .no_grad()
            .forward(batch.cloud_tensor(device))
    } else {
        net.encoder.forward(batch.cloud_tensor(device))
    };
    let [main, fine] = rows;
    if config.fine_head.is_none() {
        // One head: the rows are in batch order, each object's grasps in a run.
        let object = repeat_rows(object, batch.grasps_per_object);
        let time = sinusoidal_rows(&main.levels, config.time_features, device);
        let pred = net.forward(
            object,
            time,
            matrix(main.xt, n, sample_width(config, Head::Main), device),
        );
        let diff = pred - matrix(main.eps, n, 6, device);
        return weighted_squares(diff, main.weights, device).mean();
    }
    // The main head's rows (none, with the level weights that fine_head_only's validation
    // asks for) are left out when the fine head trains alone.
    let frozen_time_embed = frozen.then(|| net.time_embed.clone().no_grad());
    let time_embed = frozen_time_embed.as_ref().unwrap_or(&net.time_embed);
    let mut sum = Tensor::<1>::zeros([1], device);
    for (head, rows) in [(Head::Main, main), (Head::Fine, fine)] {
        let m = rows.levels.len();
        if m == 0 || (frozen && head == Head::Main) {
            continue;
        }
        let objects: Vec<i64> = rows.objects.iter().map(|&o| o as i64).collect();
        let object = object.clone().select(
            0,
            Tensor::<1, Int>::from_data(TensorData::new(objects, [m]), device),
        );
        let time =
            silu(time_embed.forward(sinusoidal_rows(&rows.levels, config.time_features, device)));
        let x = matrix(rows.xt, m, sample_width(config, head), device);
        let diff = net.forward_embedded(head, object, time, x) - matrix(rows.eps, m, 6, device);
        sum = sum + weighted_squares(diff, rows.weights, device).sum();
    }
    sum / (n * 6) as f32
}

/// A training level in `1..=num_steps`: uniform without weights, else level `t` with
/// probability `weights[t − 1] / Σ weights` (checked by [`GraspGenConfig::validate`]). The
/// uniform draw is kept as it was, so runs without weights see the same random stream.
fn draw_level(weights: Option<&[f64]>, num_steps: usize, rng: &mut StdRng) -> usize {
    match weights {
        None => rng.random_range(1..=num_steps),
        Some(weights) => draw_index(weights, weights.iter().sum(), rng) + 1,
    }
}

/// The squared errors `diff²`, each multiplied by its entry of `weights` (row-major like
/// `diff`); no weights, no multiplication (the unweighted loss).
fn weighted_squares(diff: Tensor<2>, weights: Vec<f32>, device: &Device) -> Tensor<2> {
    let squares = diff.clone() * diff;
    if weights.is_empty() {
        return squares;
    }
    let [rows, cols] = squares.dims();
    squares * matrix(weights, rows, cols, device)
}

/// Per-dimension weights of level `t`'s ε error: the Min-SNR-γ weight times the rotation
/// weight ([`min_snr_weights`], [`GraspGenConfig::rotation_weights`]). `None` when neither
/// is set: the unweighted loss, which builds no weight tensor.
fn loss_weights(schedule: &DdpmSchedule, t: usize, config: &GraspGenConfig) -> Option<[f32; 6]> {
    if config.min_snr_gamma.is_none() && config.rotation_weights.is_none() {
        return None;
    }
    let mut weights = min_snr_weights(schedule, t, config.min_snr_gamma);
    if let Some(rotation) = &config.rotation_weights {
        for w in &mut weights[3..] {
            *w *= rotation[t - 1] as f32;
        }
    }
    Some(weights)
}

/// Per-dimension Min-SNR-γ weights of level `t`: 1 without `gamma`, else
/// `min(SNR, γ) / SNR` with `SNR = ᾱ_t / (1 − ᾱ_t)` (Hang et al., 2023). For ε
/// prediction that weighs the error of `x̂0` by `min(SNR, γ)`: near the data, where `ᾱ → 1`,
/// every dimension's `x̂0` error counts alike instead of in proportion to an SNR that reaches
/// 10⁴ on translations at level 1, whose 2 mm of noise no network can predict.
fn min_snr_weights(schedule: &DdpmSchedule, t: usize, gamma: Option<f64>) -> [f32; 6] {
    let Some(gamma) = gamma else {
        return [1.0; 6];
    };
    schedule.alpha_bar(t).map(|ab| {
        let snr = ab / (1.0 - ab).max(1e-12);
        (snr.min(gamma) / snr.max(1e-12)) as f32
    })
}

/// The training examples of one head in [`eps_loss`].
#[derive(Default)]
struct HeadRows {
    xt: Vec<f32>,
    eps: Vec<f32>,
    /// Loss weight of each `eps` entry; empty for the unweighted loss.
    weights: Vec<f32>,
    levels: Vec<f64>,
    objects: Vec<usize>,
}

/// The exact denoiser of each batch object's positives, in that object's chart, when the
/// configuration trains on sampler states (empty otherwise).
fn sampler_state_denoisers(
    batch: &GraspBatch,
    config: &GraspGenConfig,
    schedule: &DdpmSchedule,
) -> Vec<Option<EmpiricalNoise>> {
    if config.sampler_states.is_none() {
        return Vec::new();
    }
    batch
        .positives
        .iter()
        .zip(&batch.frames)
        .map(|(grasps, frame)| EmpiricalNoise::new(grasps, frame, schedule.clone()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    use burn::nn::Linear;
    use grasp_priors::batch::{BatchContent, BatchShape};
    use grasp_priors::config::FineHeadConfig;
    use grasp_priors::error::PriorError;
    use grasp_priors::inference_device;
    use grasp_priors::local::LocalFeatureConfig;
    use grasp_priors::synthetic::box_dataset;
    use rand::SeedableRng;

    /// Three synthetic boxes, 16 positives each, 64 cloud points: a batch for loss checks.
    fn tiny_batch(kappa: f64) -> GraspBatch {
        let data = box_dataset(3, 128, 20, 1);
        let shape = BatchShape {
            objects: 3,
            points: 64,
            grasps_per_object: 16,
            yaw_augmentation: false,
        };
        GraspBatch::sample(
            &data,
            BatchContent::Positives,
            shape,
            kappa,
            &mut StdRng::seed_from_u64(2),
        )
        .unwrap()
    }

    /// A small ε-network's configuration and its loss on [`tiny_batch`] under a variant of that
    /// configuration, with the same draws (seed 9) for every variant.
    fn small_net_loss() -> (GraspGenConfig, impl Fn(&GraspGenConfig) -> f32) {
        let device = inference_device();
        let config = GraspGenConfig {
            head: vec![32, 32],
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let batch = tiny_batch(config.kappa);
        let schedule = DdpmSchedule::new(&config.schedule);
        let loss = move |variant: &GraspGenConfig| {
            eps_loss(
                &net,
                &batch,
                variant,
                &schedule,
                &mut StdRng::seed_from_u64(9),
                &device,
            )
            .into_scalar::<f32>()
        };
        (config, loss)
    }

    /// Every parameter value of `layers`, weights then biases, in order.
    fn values(layers: &[&Linear]) -> Vec<f32> {
        layers
            .iter()
            .flat_map(|l| {
                let mut v = l.weight.val().try_into_vec_as::<f32>().unwrap();
                if let Some(b) = &l.bias {
                    v.extend(b.val().try_into_vec_as::<f32>().unwrap());
                }
                v
            })
            .collect()
    }

    /// The parameters of an ε-network with a fine head, in four groups: encoder, time
    /// embedding, main sample embedding and head, fine sample embedding and head.
    fn parameter_groups(net: &EpsNet) -> [Vec<f32>; 4] {
        let fine = net.fine.as_ref().expect("the network has a fine head");
        let mut main = vec![&net.sample_embed];
        main.extend(&net.head.layers);
        let mut fine_layers = vec![&fine.sample_embed];
        fine_layers.extend(&fine.head.layers);
        [
            values(&net.encoder.layers.iter().collect::<Vec<_>>()),
            values(&[&net.time_embed]),
            values(&main),
            values(&fine_layers),
        ]
    }

    /// One Adam step on [`tiny_batch`] from the same network, with and without
    /// `fine_head_only`: which parameter groups moved.
    fn moved_after_one_step(fine_head_only: bool) -> [bool; 4] {
        use burn::optim::{AdamConfig, GradientsParams};
        let device = grasp_priors::training_device();
        let mut level_weights = vec![0.0; 10];
        level_weights[..2].fill(1.0);
        let config = GraspGenConfig {
            head: vec![32, 32],
            fine_head: Some(FineHeadConfig {
                levels: 2,
                local: Some(LocalFeatureConfig::franka_hand(0.03)),
            }),
            level_weights: Some(level_weights),
            fine_head_only,
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let before = parameter_groups(&net);
        let schedule = DdpmSchedule::new(&config.schedule);
        let batch = tiny_batch(config.kappa);
        let loss = eps_loss(
            &net,
            &batch,
            &config,
            &schedule,
            &mut StdRng::seed_from_u64(9),
            &device,
        );
        let grads = GradientsParams::from_grads(loss.backward(), &net);
        let after = parameter_groups(&AdamConfig::new().init().step(1e-2, net, grads));
        std::array::from_fn(|k| before[k] != after[k])
    }

    #[test]
    fn training_the_fine_head_alone_moves_only_its_parameters() {
        // encoder, time embedding, main head, fine head
        assert_eq!(moved_after_one_step(true), [false, false, false, true]);
        // Without the flag the same rows (all at the fine head's levels) move the shared
        // encoder and time embedding too, which is what the flag prevents.
        assert_eq!(moved_after_one_step(false), [true, true, false, true]);
    }

    #[test]
    fn fine_head_only_needs_a_fine_head_and_level_weights_on_its_levels() {
        let with_fine = GraspGenConfig {
            fine_head: Some(FineHeadConfig {
                levels: 2,
                local: None,
            }),
            fine_head_only: true,
            ..GraspGenConfig::default()
        };
        let why = |c: &GraspGenConfig| match c.validate() {
            Err(PriorError::InvalidConfig(why)) => why,
            other => panic!("expected a config error, got {other:?}"),
        };
        assert!(
            why(&with_fine).contains("without level_weights"),
            "{}",
            why(&with_fine)
        );
        let mut weights = vec![0.0; 10];
        weights[..2].fill(1.0);
        weights[4] = 0.5;
        let leaky = GraspGenConfig {
            level_weights: Some(weights.clone()),
            ..with_fine.clone()
        };
        assert!(why(&leaky).contains("level 5"), "{}", why(&leaky));
        weights[4] = 0.0;
        let good = GraspGenConfig {
            level_weights: Some(weights),
            ..with_fine.clone()
        };
        assert!(good.validate().is_ok());
        assert_eq!(
            good.architecture(),
            GraspGenConfig {
                level_weights: None,
                fine_head_only: false,
                ..good.clone()
            }
        );
        let no_fine = GraspGenConfig {
            fine_head: None,
            ..good
        };
        assert!(why(&no_fine).contains("no fine_head"), "{}", why(&no_fine));
    }

    /// A fine head copied from the main head ([`EpsNet::with_fine_head`]) leaves the training
    /// loss where it was, local features included (they start with zero weight): the gathered
    /// per-head rows add up to the one-head loss.
    #[test]
    fn a_copied_fine_head_leaves_the_loss_unchanged() {
        copied_fine_head_leaves_the_loss_unchanged(0);
    }

    #[test]
    fn a_copied_fine_head_leaves_the_loss_unchanged_with_fourier_features() {
        copied_fine_head_leaves_the_loss_unchanged(3);
    }

    fn copied_fine_head_leaves_the_loss_unchanged(sample_frequencies: usize) {
        let device = inference_device();
        let config = GraspGenConfig {
            head: vec![32, 32],
            sample_frequencies,
            ..GraspGenConfig::default()
        };
        let net = EpsNet::new(&config, 3, &device).unwrap();
        let fine_head = Some(FineHeadConfig {
            levels: 3,
            local: Some(LocalFeatureConfig::franka_hand(0.03)),
        });
        let fine_config = GraspGenConfig {
            fine_head,
            ..config.clone()
        };
        let fine = net.clone().with_fine_head(&fine_config);
        let batch = tiny_batch(config.kappa);
        let schedule = DdpmSchedule::new(&config.schedule);
        let loss = |net: &EpsNet, config: &GraspGenConfig| {
            eps_loss(
                net,
                &batch,
                config,
                &schedule,
                &mut StdRng::seed_from_u64(9),
                &device,
            )
            .into_scalar::<f32>()
        };
        let (one, two) = (loss(&net, &config), loss(&fine, &fine_config));
        assert!(
            (one - two).abs() < 1e-5 * one.abs().max(1.0),
            "one head {one}, copied fine head {two}"
        );
        // The copy's parameters are its own (the optimiser keys its updates by parameter id).
        let copied = fine.fine.as_ref().unwrap();
        for (a, b) in fine.head.layers.iter().zip(&copied.head.layers) {
            assert_ne!(a.weight.id, b.weight.id);
            assert_ne!(a.bias.as_ref().unwrap().id, b.bias.as_ref().unwrap().id);
        }
        assert_ne!(fine.sample_embed.weight.id, copied.sample_embed.weight.id);
        // A fine head of its own changes the loss: the split is not a no-op.
        let own = EpsNet::new(&fine_config, 3, &device).unwrap();
        let other = loss(&own, &fine_config);
        assert!(
            (one - other).abs() > 1e-4,
            "an independent fine head gave the same loss {other}"
        );
    }

    /// Min-SNR-γ weights: 1 where the SNR is below γ, `γ / SNR` above it (per dimension); a γ
    /// above every SNR gives the unweighted loss, value for value, and a small γ a smaller one.
    #[test]
    fn min_snr_weights_have_their_closed_form_and_reach_the_loss() {
        let schedule = DdpmSchedule::new(&GraspGenConfig::default().schedule);
        assert_eq!(min_snr_weights(&schedule, 1, None), [1.0; 6]);
        for t in 1..=schedule.num_steps() {
            let w = min_snr_weights(&schedule, t, Some(5.0));
            for (d, ab) in schedule.alpha_bar(t).iter().enumerate() {
                let snr = ab / (1.0 - ab);
                let expected = if snr > 5.0 { 5.0 / snr } else { 1.0 };
                assert!(
                    (w[d] as f64 - expected).abs() < 1e-6,
                    "t {t}, dim {d}: {w:?}"
                );
            }
        }
        // Level 1's translations (SNR ≈ 10⁴) are all but left out.
        assert!(min_snr_weights(&schedule, 1, Some(5.0))[0] < 1e-3);
        let (config, seeded_loss) = small_net_loss();
        let loss = |gamma| {
            seeded_loss(&GraspGenConfig {
                min_snr_gamma: gamma,
                ..config.clone()
            })
        };
        let (plain, huge, small) = (loss(None), loss(Some(1e15)), loss(Some(1.0)));
        assert!((plain - huge).abs() < 1e-6 * plain, "{plain} vs {huge}");
        assert!(
            small < 0.9 * plain,
            "γ = 1 gave {small}, unweighted {plain}"
        );
    }

    /// Rotation weights scale the rotation dimensions of their level only, compose with
    /// Min-SNR-γ, and enter the loss linearly: with every level's weight `w` the loss is the
    /// translation part plus `w` times the rotation part, so `L(3) = L(0) + 3 (L(1) − L(0))`
    /// on the same draws.
    #[test]
    fn rotation_weights_scale_the_rotation_terms_of_their_level() {
        let schedule = DdpmSchedule::new(&GraspGenConfig::default().schedule);
        let num_steps = schedule.num_steps();
        let mut per_level = vec![1.0; num_steps];
        per_level[1] = 4.0;
        let config = GraspGenConfig {
            rotation_weights: Some(per_level),
            min_snr_gamma: Some(5.0),
            ..GraspGenConfig::default()
        };
        for t in 1..=num_steps {
            let snr = min_snr_weights(&schedule, t, Some(5.0));
            let w = loss_weights(&schedule, t, &config).expect("weights are set");
            let factor = if t == 2 { 4.0 } else { 1.0 };
            assert_eq!(&w[..3], &snr[..3], "t {t}: translations changed");
            for d in 3..6 {
                assert!(
                    (w[d] - factor * snr[d]).abs() < 1e-6,
                    "t {t}, dim {d}: {w:?}"
                );
            }
        }
        let (config, seeded_loss) = small_net_loss();
        let loss = |w: f64| {
            seeded_loss(&GraspGenConfig {
                rotation_weights: Some(vec![w; num_steps]),
                ..config.clone()
            })
        };
        let (zero, one, three) = (loss(0.0), loss(1.0), loss(3.0));
        let unweighted = seeded_loss(&config);
        assert!(
            (one - unweighted).abs() < 1e-6 * unweighted,
            "{one} vs {unweighted}"
        );
        assert!(zero < one, "the rotation part is empty: {zero} vs {one}");
        let expected = zero + 3.0 * (one - zero);
        assert!(
            (three - expected).abs() < 1e-4 * expected,
            "{three} vs {expected}"
        );
    }

    #[test]
    fn weighted_levels_are_drawn_in_proportion_and_unweighted_ones_as_before() {
        // Without weights the draw is the uniform one, value for value.
        let (mut a, mut b) = (StdRng::seed_from_u64(3), StdRng::seed_from_u64(3));
        for _ in 0..200 {
            assert_eq!(draw_level(None, 10, &mut a), b.random_range(1..=10));
        }
        // Weights 4, 0, 1, 3: level 2 never, the others with probability p = w / 8. Each count
        // is Binomial(n, p); 5 standard deviations bound a miss by about 6e-7 per level.
        let weights = [4.0, 0.0, 1.0, 3.0];
        let n = 40_000;
        let mut counts = [0usize; 4];
        for _ in 0..n {
            counts[draw_level(Some(&weights), 4, &mut a) - 1] += 1;
        }
        assert_eq!(counts[1], 0, "a level of weight 0 was drawn");
        for (level, (&w, &count)) in weights.iter().zip(&counts).enumerate() {
            let p = w / 8.0;
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            assert!(
                (count as f64 - n as f64 * p).abs() <= 5.0 * sd,
                "level {}: {count} of {n}, expected {}",
                level + 1,
                n as f64 * p
            );
        }
    }
}
