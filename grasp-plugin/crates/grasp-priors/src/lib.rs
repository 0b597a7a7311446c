//! Learned grasp priors: the frozen diffusion models that the SMC engine steers. They are the
//! pretrained priors of Sec. III, each an `smc_core::Prior` with its reverse step (Eq. 6) and its
//! Tweedie estimate (Eq. 1a for the ε-network, Eq. 1b for the score network); the single-arm
//! prior's chart is also where duplicates are perturbed (Eq. 9), and the discriminator's
//! confidence ranks single-arm grasps for the CS@k metrics of Sec. V-C.
//!
//! May depend on `smc-core` (the `Prior` and `Manifold` traits), `manifolds` (SO(3), SE(3)) and
//! burn; not on any other grasp crate: a prior sees an object only as a point cloud, never as a
//! scene, a robot or a reward.
//!
//! Two priors are provided, both written in burn and trained on the CPU (by `grasp-train`)
//! because no pretrained weights can be downloaded:
//!
//! * [`graspgen`]: a GraspGen-style single-arm prior. A grasp is the 6-vector chart
//!   `[κ·(t − c), Log(R)/π]` around the object centroid `c`; a DDPM with `T = 10` steps and a
//!   compositional (per-dimension) noise schedule predicts the noise `ε` with a network that
//!   conditions on a [`pointnet`] embedding of the object cloud.
//! * [`dagdiff`]: a DAGDiff-style dual-arm prior over grasp pairs, a variance-exploding score
//!   model sampled by annealed Langevin dynamics (`T = 225`).
//!
//! A [`discriminator`] scores grasps (object embedding + pose → logit). [`batch`] defines the
//! datasets the training loop of `grasp-train` reads ([`batch::GraspDataset`]); [`checkpoint`]
//! saves and loads weights with clear errors; [`foreign`] loads PyTorch (`.pth`) and safetensors
//! checkpoints of the same architectures trained elsewhere; [`shipped`] holds the weights that
//! come with the crate; [`sha256`] checksums their tensor files. Networks compute in `f32`;
//! geometry at the boundary is `f64`.

pub mod batch;
pub mod cell_grid;
pub mod checkpoint;
pub mod config;
pub mod dagdiff;
pub mod discriminator;
pub mod error;
pub mod foreign;
pub mod frame;
pub mod graspgen;
pub mod layers;
pub mod local;
pub mod oracle;
pub mod pointnet;
pub mod sampler_states;
pub mod schedule;
pub mod sha256;
pub mod shipped;
pub mod synthetic;

pub use batch::{GraspDataset, InMemoryDataset, ObjectGrasps};
pub use checkpoint::{Checkpoint, ModelKind};
pub use config::{
    DagDiffConfig, DiscriminatorConfig, FineHeadConfig, GraspGenConfig, Head, PointNetConfig,
    SamplerStateConfig,
};
pub use dagdiff::{DagDiffPrior, ScoreNet, ScorePredictor};
pub use discriminator::{ConditionedDiscriminator, Discriminator};
pub use error::PriorError;
pub use foreign::{ForeignOptions, load_foreign};
pub use frame::ObjectFrame;
pub use graspgen::{EpsNet, GraspGenPrior, GraspGenState, NoisePredictor};
pub use local::{LocalFeatureConfig, LocalGeometry};
pub use oracle::{EmpiricalNoise, EmpiricalScore, LevelSwitch};
pub use schedule::{DdpmSchedule, VeSchedule};
pub use shipped::{Shipped, Weights};

use burn::prelude::Device;

/// The CPU device used for inference (no autodiff graph is recorded).
pub fn inference_device() -> Device {
    Device::flex()
}

/// The CPU device used for training (records the autodiff graph).
pub fn training_device() -> Device {
    Device::flex().autodiff()
}
