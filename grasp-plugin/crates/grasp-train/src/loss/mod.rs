//! The training losses of the three networks, kept out of the model files so that a network's
//! file reads like its diagram: the ε-prediction loss ([`eps`], Sec. III Eq. 1a), denoising score
//! matching ([`score`], Eq. 1b) and the discriminator's cross-entropy ([`discriminator`]).
//! [`TrainingLoss`] gives the training loop one entry point for all three.
//!
//! May depend on `grasp-priors` (the networks and their inputs) and `grasp-core`.

pub mod discriminator;
pub mod eps;
pub mod score;

use burn::prelude::*;
use rand::rngs::StdRng;

use grasp_priors::batch::GraspBatch;
use grasp_priors::checkpoint::LearnedModel;
use grasp_priors::config::{DagDiffConfig, DiscriminatorConfig, GraspGenConfig};
use grasp_priors::schedule::{DdpmSchedule, VeSchedule};
use grasp_priors::{Discriminator, EpsNet, ScoreNet};

pub use discriminator::discriminator_loss;
pub use eps::eps_loss;
pub use score::score_loss;

/// A network the training loop can train: a [`LearnedModel`] with its loss on one batch.
pub trait TrainingLoss: LearnedModel {
    /// The training loss on one batch.
    fn batch_loss(
        &self,
        batch: &GraspBatch,
        config: &Self::Config,
        rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1>;
}

impl TrainingLoss for EpsNet {
    fn batch_loss(
        &self,
        batch: &GraspBatch,
        config: &GraspGenConfig,
        rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1> {
        eps_loss(
            self,
            batch,
            config,
            &DdpmSchedule::new(&config.schedule),
            rng,
            device,
        )
    }
}

impl TrainingLoss for Discriminator {
    fn batch_loss(
        &self,
        batch: &GraspBatch,
        config: &DiscriminatorConfig,
        _rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1> {
        discriminator_loss(self, batch, config, device)
    }
}

impl TrainingLoss for ScoreNet {
    fn batch_loss(
        &self,
        batch: &GraspBatch,
        config: &DagDiffConfig,
        rng: &mut StdRng,
        device: &Device,
    ) -> Tensor<1> {
        score_loss(self, batch, config, &VeSchedule::new(config), rng, device)
    }
}
