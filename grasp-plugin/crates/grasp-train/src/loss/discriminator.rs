//! The binary cross-entropy loss of the grasp discriminator, whose confidence ranks the
//! single-arm grasps (paper Sec. V-C) and may enter the steering reward as a quality term.
//!
//! May depend on the network's public parts ([`grasp_priors::Discriminator`] and its pose
//! inputs); the model file itself knows nothing about training.

use burn::prelude::*;
use burn::tensor::activation::log_sigmoid;

use grasp_priors::batch::GraspBatch;
use grasp_priors::config::DiscriminatorConfig;
use grasp_priors::discriminator::Discriminator;
use grasp_priors::layers::{matrix, repeat_rows};
use grasp_priors::local::{LocalGeometry, pose_input_width, push_pose_input};

/// Mean binary cross-entropy of the batch's labelled grasps, written with `log σ` for
/// numerical stability: `−[y log σ(z) + (1 − y) log σ(−z)]`.
pub fn discriminator_loss(
    net: &Discriminator,
    batch: &GraspBatch,
    config: &DiscriminatorConfig,
    device: &Device,
) -> Tensor<1> {
    let n = batch.grasps.len();
    let width = pose_input_width(config.local.as_ref());
    let locals = LocalGeometry::for_batch(batch, config.local.as_ref());
    let mut feats = Vec::with_capacity(n * width);
    for (i, pose) in batch.grasps.iter().enumerate() {
        let object = i / batch.grasps_per_object;
        push_pose_input(
            &batch.frames[object],
            locals[object].as_ref(),
            pose,
            &mut feats,
        );
    }
    let y: Vec<f32> = batch
        .labels
        .iter()
        .map(|&l| if l { 1.0 } else { 0.0 })
        .collect();
    let object = repeat_rows(
        net.encoder.forward(batch.cloud_tensor(device)),
        batch.grasps_per_object,
    );
    let z = net.forward(object, matrix(feats, n, width, device));
    let y = matrix(y, n, 1, device);
    let ll = y.clone() * log_sigmoid(z.clone()) + (y.neg() + 1.0) * log_sigmoid(z.neg());
    ll.mean().neg()
}
