//! The denoising score-matching loss of the dual-arm DAGDiff-style score network (paper Sec. III,
//! Eq. 1b: the score whose Tweedie estimate the Langevin sampler and the steering use).
//!
//! May depend on the network's public parts ([`grasp_priors::ScoreNet`], its pair features and
//! schedule); the model file itself knows nothing about training.

use burn::prelude::*;
use rand::RngExt;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

use grasp_priors::batch::GraspBatch;
use grasp_priors::config::DagDiffConfig;
use grasp_priors::dagdiff::{ScoreNet, pair_features, pair_width, perturb};
use grasp_priors::layers::{matrix, repeat_rows, sinusoidal_rows};
use grasp_priors::local::LocalGeometry;
use grasp_priors::schedule::VeSchedule;

/// Denoising score matching on a pair batch: per pair a level `σ` from the annealed levels,
/// noise `ε ~ N(0, I_12)`, the noisy pair `t + σ ε_t / κ`, `Exp(σ ε_ω) R`, and the loss
/// `mean ‖σ s_θ + ε‖²` (the usual σ²-weighted DSM loss, whose target is the unit-scale `−ε`).
pub fn score_loss(
    net: &ScoreNet,
    batch: &GraspBatch,
    config: &DagDiffConfig,
    schedule: &VeSchedule,
    rng: &mut StdRng,
    device: &Device,
) -> Tensor<1> {
    let n = batch.pairs.len();
    let width = pair_width(config);
    let locals = LocalGeometry::for_batch(batch, config.local.as_ref());
    let mut feats = Vec::with_capacity(n * width);
    let mut eps = Vec::with_capacity(n * 12);
    let mut log_sigmas = Vec::with_capacity(n);
    let noisy_levels = (schedule.num_steps() - config.noise_free_steps).max(1);
    for (i, pair) in batch.pairs.iter().enumerate() {
        let object = i / batch.grasps_per_object;
        let frame = &batch.frames[object];
        let t = config.noise_free_steps + rng.random_range(1..=noisy_levels);
        let sigma = schedule.sigma(t);
        let mut noisy = *pair;
        for (arm, out) in pair.iter().zip(noisy.iter_mut()) {
            let e: [f64; 6] = std::array::from_fn(|_| StandardNormal.sample(&mut *rng));
            *out = perturb(frame, arm, &e, sigma);
            eps.extend(e.iter().map(|&v| v as f32));
        }
        pair_features(frame, locals[object].as_ref(), &noisy, &mut feats);
        log_sigmas.push(sigma.ln());
    }
    let object = repeat_rows(
        net.encoder.forward(batch.cloud_tensor(device)),
        batch.grasps_per_object,
    );
    let noise = sinusoidal_rows(&log_sigmas, config.time_features, device);
    let pred = net.forward(object, noise, matrix(feats, n, width, device));
    let diff = pred + matrix(eps, n, 12, device);
    (diff.clone() * diff).mean()
}
