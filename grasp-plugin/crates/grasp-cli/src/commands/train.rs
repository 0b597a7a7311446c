//! `steer2grasp train`: fits one of the learned models on a dataset folder.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};

use grasp_priors::{Checkpoint, ModelKind};
use grasp_train::{TrainConfig, TrainJob};
use grasp_viz::plot::save_loss_curve;

/// Which model to train.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PriorChoice {
    /// The single-arm GraspGen-style ε-network (needs a `single` dataset).
    Graspgen,
    /// The single-arm grasp discriminator (needs a `single` dataset).
    Discriminator,
    /// The dual-arm DAGDiff-style score network (needs a `dual` dataset).
    Dagdiff,
}

/// Arguments of `steer2grasp train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Which model.
    #[arg(long, value_enum)]
    prior: PriorChoice,
    /// A dataset folder written by `steer2grasp data` (with its manifest.json).
    #[arg(long)]
    data: PathBuf,
    /// Where the trained weights go: FILE.bpk and FILE.json (any extension is replaced).
    #[arg(long)]
    out: PathBuf,
    /// Folder of the run's checkpoints, optimiser state and loss history (default: FILE.run);
    /// rerunning with the same folder resumes after its last epoch.
    #[arg(long)]
    run_dir: Option<PathBuf>,
    /// A JSON model configuration (architecture, schedule, κ); default: the built-in one.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Start a new run from these trained weights (FILE.bpk + FILE.json) instead of a fresh
    /// initialisation, with a fresh optimiser (fine-tuning). Their configuration must match
    /// --config, except that a GraspGen network may gain a fine head (`fine_head`), which starts
    /// as a copy of its head. Not read once the run folder holds a run: that run resumes.
    #[arg(long, value_name = "FILE")]
    init: Option<PathBuf>,
    /// Translation scale κ (1/m); default: derived from the training grasps.
    #[arg(long)]
    kappa: Option<f64>,
    /// Epochs in total.
    #[arg(long, default_value_t = 20)]
    epochs: usize,
    /// Optimiser steps per epoch.
    #[arg(long, default_value_t = 200)]
    steps_per_epoch: usize,
    /// Objects per batch (each object's cloud is encoded once per batch).
    #[arg(long, default_value_t = 16)]
    objects_per_batch: usize,
    /// Points sampled per cloud in a batch.
    #[arg(long, default_value_t = 512)]
    points: usize,
    /// Grasps (or pairs) per object per batch.
    #[arg(long, default_value_t = 64)]
    grasps_per_object: usize,
    /// Surface points stored per object (batches draw `--points` of them).
    #[arg(long, default_value_t = 2048)]
    cloud_points: usize,
    /// Adam learning rate at the start (decays along a half cosine unless --constant-lr).
    #[arg(long, default_value_t = 1e-3)]
    lr: f64,
    /// Keep the learning rate constant.
    #[arg(long)]
    constant_lr: bool,
    /// Switch the random yaw augmentation off.
    #[arg(long)]
    no_augmentation: bool,
    /// Seed of initialisation, clouds, batches and noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Start afresh when the run folder holds a run of other settings: move it to RUN_DIR.old-K.
    #[arg(long)]
    force_new: bool,
}

/// Runs `steer2grasp train`.
pub fn exec(args: &TrainArgs) -> Result<(), String> {
    let started = Instant::now();
    let job = args.job();
    let loaded = job.load()?;
    println!(
        "{} training objects, {} held out; κ = {} /m; loaded in {:.1} s",
        loaded.train_objects(),
        loaded.held_out_objects(),
        loaded.kappa,
        started.elapsed().as_secs_f64()
    );
    let report = loaded.fit()?;
    if let Some(old) = &report.moved_aside {
        println!("moved the previous run to {}", old.display());
    }
    let means = report.epoch_means();
    let plot = args.out.with_extension("loss.png");
    if let Some(p) = report.loss_points() {
        save_loss_curve(&plot, p.epochs_done, &p.steps, &p.epoch_means, &p.held_out)
            .map_err(|e| e.to_string())?;
    }
    println!(
        "trained {} epochs ({} in this run) in {:.0} s, median step {:.0} ms; loss {:.4} → {:.4}{}",
        report.epochs_done,
        report.epochs_done - report.start_epoch,
        started.elapsed().as_secs_f64(),
        report.median_step_ms,
        means.first().copied().unwrap_or(f64::NAN),
        means.last().copied().unwrap_or(f64::NAN),
        report
            .validation
            .last()
            .map(|v| format!(", held-out {:.4}", v.loss))
            .unwrap_or_default(),
    );
    println!(
        "wrote {} (+ .json), loss curve {} and {}/loss.csv",
        Checkpoint::at(&args.out).weights.display(),
        plot.display(),
        job.run_dir().display()
    );
    Ok(())
}

impl TrainArgs {
    /// The library's job for these arguments.
    fn job(&self) -> TrainJob {
        TrainJob {
            model: match self.prior {
                PriorChoice::Graspgen => ModelKind::GraspGen,
                PriorChoice::Discriminator => ModelKind::Discriminator,
                PriorChoice::Dagdiff => ModelKind::DagDiff,
            },
            data: self.data.clone(),
            out: self.out.clone(),
            run_dir: self.run_dir.clone(),
            config: self.config.clone(),
            init: self.init.clone(),
            kappa: self.kappa,
            cloud_points: self.cloud_points,
            run: TrainConfig {
                seed: self.seed,
                epochs: self.epochs,
                steps_per_epoch: self.steps_per_epoch,
                objects_per_batch: self.objects_per_batch,
                points_per_cloud: self.points,
                grasps_per_object: self.grasps_per_object,
                learning_rate: self.lr,
                checkpoint_every: 1,
                progress: !self.quiet,
                yaw_augmentation: !self.no_augmentation,
                cosine_decay: !self.constant_lr,
                validation_batches: 0,
            },
            force_new: self.force_new,
        }
    }
}
