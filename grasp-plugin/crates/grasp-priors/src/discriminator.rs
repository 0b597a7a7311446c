//! Grasp discriminator: how likely a grasp on an object succeeds.
//!
//! ```text
//!   cloud [B, P, 3] ─ PointNet ─ object embedding [B, 256] ─ repeat per grasp ─┐
//!   pose features [n, 12] ─ Linear 12→128 ─ SiLU ─ pose embedding [n, 128] ────┴─ concat ─ MLP 256 → 256 → 1 ─ logit
//! ```
//! `sigmoid(logit)` is the grasp confidence; training minimises binary cross-entropy on labelled
//! grasps.

use burn::nn::Linear;
use burn::prelude::*;
use burn::tensor::activation::{sigmoid, silu};
use manifolds::SE3;
use rand::SeedableRng;
use rand::rngs::StdRng;

use super::config::DiscriminatorConfig;
use super::error::PriorError;
use super::frame::ObjectFrame;
use super::graspgen::read_rows;
use super::layers::{Mlp, cloud_input, matrix, seeded_linear};
use super::local::{LocalGeometry, pose_input_width, push_pose_input};
use super::pointnet::PointNet;

/// The discriminator network.
#[derive(Module, Debug)]
pub struct Discriminator {
    /// Object encoder.
    pub encoder: PointNet,
    /// Pose features → pose embedding.
    pub pose_embed: Linear,
    /// Concatenated embeddings → logit.
    pub head: Mlp,
}

impl Discriminator {
    /// A freshly initialised discriminator; the same `seed` gives the same weights.
    pub fn new(
        config: &DiscriminatorConfig,
        seed: u64,
        device: &Device,
    ) -> Result<Self, PriorError> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let encoder = PointNet::new(&config.pointnet, &mut rng, device);
        let pose_embed = seeded_linear(
            pose_input_width(config.local.as_ref()),
            config.pose_dim,
            &mut rng,
            device,
        );
        let mut widths = vec![config.pointnet.embedding_dim() + config.pose_dim];
        widths.extend_from_slice(&config.head);
        widths.push(1);
        Ok(Self {
            encoder,
            pose_embed,
            head: Mlp::new(&widths, &mut rng, device),
        })
    }

    /// Logits `[n, 1]` for object embeddings `[n, E]` (or `[1, E]`, broadcast) and pose inputs
    /// `[n, W]` ([`push_pose_input`]).
    pub fn forward(&self, object: Tensor<2>, poses: Tensor<2>) -> Tensor<2> {
        let [n, _] = poses.dims();
        let [_, e] = object.dims();
        let pose = silu(self.pose_embed.forward(poses));
        self.head
            .forward(Tensor::cat(vec![object.expand([n, e]), pose], 1))
    }

    /// Confidence `sigmoid(logit)` in `[0, 1]` of every grasp on one object (world frame).
    pub fn confidence(
        &self,
        config: &DiscriminatorConfig,
        cloud: &[[f32; 3]],
        grasps: &[SE3],
    ) -> Result<Vec<f64>, PriorError> {
        Ok(ConditionedDiscriminator::new(self, config, cloud)?.confidence(grasps))
    }
}

/// A discriminator conditioned on one object: the cloud is encoded and indexed once, so each
/// later call pays only for the poses (what a steering reward needs at every resampling level).
#[derive(Debug)]
pub struct ConditionedDiscriminator {
    net: Discriminator,
    object: Tensor<2>,
    local: Option<LocalGeometry>,
    frame: ObjectFrame,
    width: usize,
    device: Device,
}

impl ConditionedDiscriminator {
    /// Encodes `cloud` (world frame) once. Fails, naming the reason, on a cloud that gives no
    /// object frame (empty or non-finite) or on an invalid local-feature configuration.
    pub fn new(
        discriminator: &Discriminator,
        config: &DiscriminatorConfig,
        cloud: &[[f32; 3]],
    ) -> Result<Self, PriorError> {
        let frame = ObjectFrame::of_cloud(cloud, config.kappa)?;
        let device = super::inference_device();
        let net = discriminator.valid().no_grad();
        let object = net.encoder.forward(cloud_input(&frame, cloud, &device));
        let local = config
            .local
            .as_ref()
            .map(|l| LocalGeometry::new(cloud, l))
            .transpose()?;
        Ok(Self {
            net,
            object,
            local,
            frame,
            width: pose_input_width(config.local.as_ref()),
            device,
        })
    }

    /// Confidence `sigmoid(logit)` in `[0, 1]` of every grasp (world frame) on the object.
    pub fn confidence(&self, grasps: &[SE3]) -> Vec<f64> {
        if grasps.is_empty() {
            return Vec::new();
        }
        let mut feats = Vec::with_capacity(grasps.len() * self.width);
        for g in grasps {
            push_pose_input(&self.frame, self.local.as_ref(), g, &mut feats);
        }
        let poses = matrix(feats, grasps.len(), self.width, &self.device);
        let p = sigmoid(self.net.forward(self.object.clone(), poses));
        read_rows::<1>(p).into_iter().map(|r| r[0]).collect()
    }
}
