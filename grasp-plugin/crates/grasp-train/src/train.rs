//! The training loop: Adam, seeded, resumable, with a progress bar and a loss curve.
//!
//! A run writes into one directory:
//!
//! | file | content |
//! |---|---|
//! | `model.bpk`, `model.json` | the latest weights and the model configuration ([`Checkpoint`]) |
//! | `optimizer.bpk` | Adam's moments, keyed by parameter id |
//! | `state.json` | epochs done, the seed, the training configuration and the loss history |
//! | `loss.csv` | `epoch,step,loss`, one row per optimiser step |
//!
//! Randomness is re-derived at the start of every epoch from `(seed, epoch)`, so the RNG
//! position of a run is just its epoch counter: resuming after epoch `k` draws exactly the
//! batches and noise the uninterrupted run would have drawn.
//!
//! A resume must use the settings the run started with (see [`TrainConfig::resume_changes`]):
//! only the epoch count (to extend a run), the progress bar, the checkpoint interval and the
//! validation batches may change; anything else is refused, naming the setting, old and new.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams};

use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use crate::loss::TrainingLoss;
use grasp_priors::batch::{BatchShape, GraspBatch, GraspDataset};
use grasp_priors::checkpoint::{Checkpoint, io_error, write_json};
use grasp_priors::error::PriorError;

/// Settings of one training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Seed of the weight initialisation and of every epoch's batches and noise.
    pub seed: u64,
    /// Total number of epochs (a resumed run continues up to this count); at least 1.
    pub epochs: usize,
    /// Optimiser steps per epoch.
    pub steps_per_epoch: usize,
    /// Objects per batch. Objects are drawn with replacement, and a batch draws at most as many
    /// objects as the data set holds: a larger value is capped at the data set's object count
    /// (a batch's memory grows with its objects, and further draws only repeat objects), so
    /// asking for more objects than there are trains on batches of that many.
    pub objects_per_batch: usize,
    /// Points sampled per cloud.
    pub points_per_cloud: usize,
    /// Grasps (or pairs) per object per batch.
    pub grasps_per_object: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Save a checkpoint every this many epochs (and always after the last one).
    pub checkpoint_every: usize,
    /// Show a progress bar on the terminal.
    pub progress: bool,
    /// Random yaw rotation of every drawn object (see [`BatchShape::yaw_augmentation`]).
    #[serde(default)]
    pub yaw_augmentation: bool,
    /// Decay the learning rate along a half cosine to 5 % of its start over the whole run
    /// (large early steps, fine late ones; the last epochs then settle instead of jittering).
    #[serde(default)]
    pub cosine_decay: bool,
    /// Batches of the held-out set scored after every epoch (0: no validation).
    #[serde(default)]
    pub validation_batches: usize,
}

impl TrainConfig {
    /// The settings a resume of a run begun with `self` would change, as `name: was OLD, now
    /// NEW`: all but `epochs`, `progress`, `checkpoint_every` and `validation_batches`, which do
    /// not change what the steps so far did.
    pub fn resume_changes(&self, new: &TrainConfig) -> Vec<String> {
        let mut out = Vec::new();
        let mut f = |name: &str, a: String, b: String| {
            if a != b {
                out.push(format!("{name}: was {a}, now {b}"));
            }
        };
        f("seed", self.seed.to_string(), new.seed.to_string());
        f(
            "steps_per_epoch",
            self.steps_per_epoch.to_string(),
            new.steps_per_epoch.to_string(),
        );
        f(
            "objects_per_batch",
            self.objects_per_batch.to_string(),
            new.objects_per_batch.to_string(),
        );
        f(
            "points_per_cloud",
            self.points_per_cloud.to_string(),
            new.points_per_cloud.to_string(),
        );
        f(
            "grasps_per_object",
            self.grasps_per_object.to_string(),
            new.grasps_per_object.to_string(),
        );
        f(
            "learning_rate",
            self.learning_rate.to_string(),
            new.learning_rate.to_string(),
        );
        f(
            "yaw_augmentation",
            self.yaw_augmentation.to_string(),
            new.yaw_augmentation.to_string(),
        );
        f(
            "cosine_decay",
            self.cosine_decay.to_string(),
            new.cosine_decay.to_string(),
        );
        out
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            epochs: 10,
            steps_per_epoch: 100,
            objects_per_batch: 16,
            points_per_cloud: 1024,
            grasps_per_object: 64,
            learning_rate: 1e-3,
            checkpoint_every: 1,
            progress: true,
            yaw_augmentation: true,
            cosine_decay: false,
            validation_batches: 4,
        }
    }
}

/// One optimiser step's loss.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepLoss {
    /// Epoch (0-based).
    pub epoch: usize,
    /// Step within the epoch.
    pub step: usize,
    /// Loss value.
    pub loss: f32,
}

/// The held-out loss after one epoch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationLoss {
    /// Epoch (0-based) after which it was measured.
    pub epoch: usize,
    /// Mean loss over the validation batches (the same batches every epoch).
    pub loss: f32,
}

/// Persistent training state (`state.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct TrainState {
    epochs_done: usize,
    train: TrainConfig,
    history: Vec<StepLoss>,
    #[serde(default)]
    validation: Vec<ValidationLoss>,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct TrainReport {
    /// Epoch the run started at (non-zero when resumed).
    pub start_epoch: usize,
    /// Epochs completed in total, including those of earlier runs.
    pub epochs_done: usize,
    /// Loss of every step of every run so far.
    pub history: Vec<StepLoss>,
    /// Held-out loss after every epoch (empty without a validation set).
    pub validation: Vec<ValidationLoss>,
    /// Median wall time of one optimiser step in this run (ms), 0 if no step ran.
    pub median_step_ms: f64,
    /// Where a forced new run moved the previous run's files (set by the training job).
    pub moved_aside: Option<PathBuf>,
}

/// A run's losses as points on an epoch axis, ready to plot.
#[derive(Clone, Debug, PartialEq)]
pub struct LossPoints {
    /// Epochs completed in total.
    pub epochs_done: usize,
    /// Every step's loss at `epoch + step / steps_per_epoch`.
    pub steps: Vec<(f64, f64)>,
    /// Each epoch's mean loss at the epoch's middle.
    pub epoch_means: Vec<(f64, f64)>,
    /// The held-out loss at the end of each epoch.
    pub held_out: Vec<(f64, f64)>,
}

impl TrainReport {
    /// The losses as [`LossPoints`]; `None` before any step.
    pub fn loss_points(&self) -> Option<LossPoints> {
        if self.history.is_empty() {
            return None;
        }
        let steps_per_epoch = self.history.iter().map(|s| s.step + 1).max().unwrap_or(1) as f64;
        let x = |epoch: usize, step: usize| epoch as f64 + step as f64 / steps_per_epoch;
        Some(LossPoints {
            epochs_done: self.epochs_done,
            steps: self
                .history
                .iter()
                .map(|s| (x(s.epoch, s.step), s.loss as f64))
                .collect(),
            epoch_means: self
                .epoch_means()
                .into_iter()
                .enumerate()
                .map(|(e, m)| (e as f64 + 0.5, m))
                .collect(),
            held_out: self
                .validation
                .iter()
                .map(|v| (v.epoch as f64 + 1.0, v.loss as f64))
                .collect(),
        })
    }

    /// Mean loss of each epoch.
    pub fn epoch_means(&self) -> Vec<f64> {
        let epochs = self.history.iter().map(|s| s.epoch + 1).max().unwrap_or(0);
        (0..epochs)
            .map(|e| {
                let v: Vec<f64> = self
                    .history
                    .iter()
                    .filter(|s| s.epoch == e)
                    .map(|s| s.loss as f64)
                    .collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            })
            .collect()
    }
}

/// The files of a run directory.
#[derive(Clone, Debug)]
pub struct RunFiles {
    /// Latest model weights and configuration.
    pub model: Checkpoint,
    /// Optimiser state.
    pub optimizer: PathBuf,
    /// Epoch counter, training configuration and loss history.
    pub state: PathBuf,
    /// Loss curve.
    pub loss_csv: PathBuf,
    /// Held-out loss per epoch.
    pub validation_csv: PathBuf,
}

impl RunFiles {
    /// The files in `dir`.
    pub fn in_dir(dir: &Path) -> Self {
        Self {
            model: Checkpoint::at(dir.join("model")),
            optimizer: dir.join("optimizer.bpk"),
            state: dir.join("state.json"),
            loss_csv: dir.join("loss.csv"),
            validation_csv: dir.join("validation.csv"),
        }
    }
}

/// Trains `M` on `dataset`, writing checkpoints into `dir`. If `dir` already holds a run of the
/// same model configuration (up to what [`LearnedModel::resumable`] lets change), training
/// resumes after its last completed epoch (model, Adam state, epoch counter and loss history
/// are restored); a run of another configuration is refused rather than overwritten.
pub fn train<M: TrainingLoss>(
    dataset: &dyn GraspDataset,
    config: &M::Config,
    train: &TrainConfig,
    dir: &Path,
) -> Result<(M, TrainReport), PriorError> {
    train_validated(dataset, None, config, train, dir)
}

/// [`train`] with a held-out set: after every epoch the mean loss over
/// `train.validation_batches` fixed batches of `validation` is recorded (`validation.csv`).
pub fn train_validated<M: TrainingLoss>(
    dataset: &dyn GraspDataset,
    validation: Option<&dyn GraspDataset>,
    config: &M::Config,
    train: &TrainConfig,
    dir: &Path,
) -> Result<(M, TrainReport), PriorError> {
    run(dataset, validation, config, train, dir, None)
}

/// [`train_validated`] for a new run that starts from the trained weights at `init` instead of
/// a fresh initialisation (fine-tuning; [`LearnedModel::warm_start`] says which stored
/// configurations fit `config`). Adam starts afresh. Once `dir` holds a run, calling this again
/// resumes that run and `init` is not read.
pub fn train_warm_started<M: TrainingLoss>(
    dataset: &dyn GraspDataset,
    validation: Option<&dyn GraspDataset>,
    config: &M::Config,
    train: &TrainConfig,
    dir: &Path,
    init: &Checkpoint,
) -> Result<(M, TrainReport), PriorError> {
    run(dataset, validation, config, train, dir, Some(init))
}

fn run<M: TrainingLoss>(
    dataset: &dyn GraspDataset,
    validation: Option<&dyn GraspDataset>,
    config: &M::Config,
    train: &TrainConfig,
    dir: &Path,
    init: Option<&Checkpoint>,
) -> Result<(M, TrainReport), PriorError> {
    if train.steps_per_epoch == 0 || !(train.learning_rate > 0.0 && train.learning_rate.is_finite())
    {
        return Err(PriorError::InvalidConfig(
            "steps_per_epoch must be positive and the learning rate positive".into(),
        ));
    }
    if train.epochs == 0 {
        return Err(PriorError::InvalidConfig(
            "epochs must be at least 1: a run of 0 epochs trains nothing and has no loss".into(),
        ));
    }
    fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    let files = RunFiles::in_dir(dir);
    let device = grasp_priors::training_device();
    let mut optim = AdamConfig::new().init();

    let (mut model, mut state) = if files.state.is_file() {
        let text = fs::read_to_string(&files.state).map_err(|e| io_error(&files.state, e))?;
        let state: TrainState =
            serde_json::from_str(&text).map_err(|e| io_error(&files.state, e))?;
        let (model, stored): (M, M::Config) = files.model.load(&device)?;
        if !M::resumable(&stored, config) {
            return Err(PriorError::InvalidConfig(format!(
                "{} holds a run of another model configuration; use a fresh directory",
                dir.display()
            )));
        }
        let changes = state.train.resume_changes(train);
        if !changes.is_empty() {
            return Err(PriorError::InvalidConfig(format!(
                "{}: resuming a run with other training settings ({}); rerun with the run's \
                 settings, or use a fresh directory",
                files.state.display(),
                changes.join("; ")
            )));
        }
        optim = optim
            .load(&files.optimizer)
            .map_err(|e| io_error(&files.optimizer, e))?;
        (
            model,
            TrainState {
                train: train.clone(),
                ..state
            },
        )
    } else {
        let model = match init {
            Some(init) => {
                M::validate(config)?;
                let (model, stored): (M, M::Config) = init.load(&device)?;
                M::warm_start(model, &stored, config).map_err(|e| match e {
                    PriorError::InvalidConfig(why) => {
                        PriorError::InvalidConfig(format!("{}: {why}", init.meta.display()))
                    }
                    other => other,
                })?
            }
            None => M::build(config, train.seed, &device)?,
        };
        (
            model,
            TrainState {
                epochs_done: 0,
                train: train.clone(),
                history: Vec::new(),
                validation: Vec::new(),
            },
        )
    };

    let shape = BatchShape {
        objects: batch_objects(train.objects_per_batch, dataset),
        points: train.points_per_cloud,
        grasps_per_object: train.grasps_per_object,
        yaw_augmentation: train.yaw_augmentation,
    };
    let start_epoch = state.epochs_done;
    let remaining = train.epochs.saturating_sub(start_epoch);
    let bar = progress_bar(train.progress, (remaining * train.steps_per_epoch) as u64);
    let mut step_ms = Vec::with_capacity(remaining * train.steps_per_epoch);

    let total_steps = (train.epochs * train.steps_per_epoch).max(1);
    for epoch in start_epoch..train.epochs {
        let mut rng = epoch_rng(train.seed, epoch);
        for step in 0..train.steps_per_epoch {
            let started = Instant::now();
            let batch = GraspBatch::sample(dataset, M::CONTENT, shape, M::kappa(config), &mut rng)?;
            let loss = model.batch_loss(&batch, config, &mut rng, &device);
            let value = loss.clone().into_scalar::<f32>();
            if !value.is_finite() {
                return Err(PriorError::InvalidConfig(format!(
                    "the loss became {value} at epoch {epoch}, step {step}: lower the learning rate"
                )));
            }
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            let lr = learning_rate(train, epoch * train.steps_per_epoch + step, total_steps);
            model = optim.step(lr, model, grads);
            step_ms.push(started.elapsed().as_secs_f64() * 1e3);
            state.history.push(StepLoss {
                epoch,
                step,
                loss: value,
            });
            bar.set_message(format!("epoch {epoch} loss {value:.4}"));
            bar.inc(1);
        }
        if let Some(held_out) = validation.filter(|_| train.validation_batches > 0) {
            let loss = validation_loss(&model, held_out, config, train, shape, &device)?;
            state.validation.push(ValidationLoss { epoch, loss });
        }
        state.epochs_done = epoch + 1;
        if state.epochs_done % train.checkpoint_every.max(1) == 0
            || state.epochs_done == train.epochs
        {
            save_run(&files, &model, config, &optim, &state)?;
        }
    }
    bar.finish_and_clear();
    step_ms.sort_by(f64::total_cmp);
    let median_step_ms = step_ms.get(step_ms.len() / 2).copied().unwrap_or(0.0);
    Ok((
        model,
        TrainReport {
            start_epoch,
            epochs_done: state.epochs_done,
            history: state.history,
            validation: state.validation,
            median_step_ms,
            moved_aside: None,
        },
    ))
}

/// Objects drawn per batch: `objects_per_batch`, capped at the data set's object count (more
/// draws with replacement only repeat objects, and a batch's memory grows with its objects). The
/// held-out batches use the same count.
fn batch_objects(objects_per_batch: usize, dataset: &dyn GraspDataset) -> usize {
    objects_per_batch.min(dataset.num_objects().max(1))
}

/// The step size at optimiser step `k` of `total`.
fn learning_rate(train: &TrainConfig, k: usize, total: usize) -> f64 {
    if !train.cosine_decay {
        return train.learning_rate;
    }
    let progress = k as f64 / total as f64;
    let floor = 0.05;
    train.learning_rate
        * (floor + (1.0 - floor) * 0.5 * (1.0 + (std::f64::consts::PI * progress).cos()))
}

/// Mean loss over fixed held-out batches: the RNG is re-seeded from the training seed alone, so
/// every epoch scores the same objects, grasps and noise and the curve compares like with like.
fn validation_loss<M: TrainingLoss>(
    model: &M,
    held_out: &dyn GraspDataset,
    config: &M::Config,
    train: &TrainConfig,
    shape: BatchShape,
    device: &burn::prelude::Device,
) -> Result<f32, PriorError> {
    let mut rng = epoch_rng(train.seed ^ 0x005E_ED0F_DA7A, usize::MAX);
    let shape = BatchShape {
        yaw_augmentation: false,
        ..shape
    };
    let mut sum = 0.0;
    for _ in 0..train.validation_batches {
        let batch = GraspBatch::sample(held_out, M::CONTENT, shape, M::kappa(config), &mut rng)?;
        sum += model
            .batch_loss(&batch, config, &mut rng, device)
            .into_scalar::<f32>();
    }
    Ok(sum / train.validation_batches as f32)
}

fn save_run<M: TrainingLoss>(
    files: &RunFiles,
    model: &M,
    config: &M::Config,
    optim: &burn::optim::ModuleOptimizer,
    state: &TrainState,
) -> Result<(), PriorError> {
    files.model.save(model, config)?;
    optim
        .save(&files.optimizer)
        .map_err(|e| io_error(&files.optimizer, e))?;
    let mut csv = String::from("epoch,step,loss\n");
    for s in &state.history {
        csv.push_str(&format!("{},{},{}\n", s.epoch, s.step, s.loss));
    }
    fs::write(&files.loss_csv, csv).map_err(|e| io_error(&files.loss_csv, e))?;
    let mut val = String::from("epoch,loss\n");
    for v in &state.validation {
        val.push_str(&format!("{},{}\n", v.epoch, v.loss));
    }
    fs::write(&files.validation_csv, val).map_err(|e| io_error(&files.validation_csv, e))?;
    // The state is written last: a run interrupted while saving resumes from the previous one.
    write_json(&files.state, state)
}

/// The RNG of one epoch, a pure function of `(seed, epoch)` (SplitMix64 mixing keeps nearby
/// seeds and epochs far apart).
pub fn epoch_rng(seed: u64, epoch: usize) -> StdRng {
    let mut z = seed
        ^ (epoch as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    StdRng::seed_from_u64(z ^ (z >> 31))
}

fn progress_bar(visible: bool, total: u64) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} [{elapsed_precise}<{eta_precise}] {msg}")
    {
        bar.set_style(style);
    }
    bar
}
