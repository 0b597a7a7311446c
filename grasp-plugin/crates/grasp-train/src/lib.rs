//! Making the priors: grasp data generation on procedural objects, the networks' losses, the
//! seeded, resumable training loop and weight averaging. This is the offline side of the
//! paper's frozen priors (Sec. III): GraspGen-style and DAGDiff-style models trained here on
//! the CPU because no pretrained weights can be downloaded.
//!
//! May depend on `grasp-core` (objects, grippers, grasp geometry), `grasp-priors` (the
//! networks) and `grasp-physics` (hold-test labels); never on steering, evaluation or plotting.
//!
//! - [`data`]: the dataset pipeline (objects, antipodal candidates, analytic and physics
//!   labels), resumable, one JSON file per object.
//! - [`loss`]: the three networks' losses behind [`loss::TrainingLoss`].
//! - [`train`](mod@train): the training loop with held-out loss and checkpoints.
//! - [`job`]: one training job from a dataset folder, as the `train` command runs it.
//! - [`average`]: parameter-wise averaging of checkpoints.

pub mod average;
pub mod data;
pub mod job;
pub mod loss;
pub mod train;

pub use job::{LoadedJob, TrainJob};
pub use train::{
    LossPoints, TrainConfig, TrainReport, ValidationLoss, train, train_validated,
    train_warm_started,
};
