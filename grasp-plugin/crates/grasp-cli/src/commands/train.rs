//! `steer2grasp train`: fits one of the learned models on a dataset folder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use grasp_viz::plot::{LinePlot, PlotError, RGBColor, Series};

use grasp_train::data::training_set::{Split, load_folder, suggest_kappa, training_set};
use grasp_priors::{
    Checkpoint, DagDiffConfig, Discriminator, DiscriminatorConfig, EpsNet, GraspGenConfig,
    ScoreNet,
};
use grasp_train::loss::TrainingLoss;
use grasp_train::{TrainConfig, TrainReport, train_validated, train_warm_started};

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
}

/// Runs `steer2grasp train`.
pub fn exec(args: &TrainArgs) -> Result<(), String> {
    let started = Instant::now();
    let load = |split| {
        load_folder(&args.data, split, args.cloud_points, args.seed).map_err(|e| e.to_string())
    };
    let train_objects = load(Split::Train)?;
    let val_objects = load(Split::Validation)?;
    let train_set = training_set(&train_objects);
    let val_set = training_set(&val_objects);
    if train_set.objects.is_empty() {
        return Err(format!(
            "{}: no training objects with grasps",
            args.data.display()
        ));
    }
    let kappa = match args.kappa {
        Some(k) => k,
        None => suggest_kappa(&train_set).ok_or_else(|| {
            format!(
                "{}: no positive grasp to derive κ from",
                args.data.display()
            )
        })?,
    };
    println!(
        "{} training objects, {} held out; κ = {kappa} /m; loaded in {:.1} s",
        train_set.objects.len(),
        val_set.objects.len(),
        started.elapsed().as_secs_f64()
    );
    let run = TrainConfig {
        seed: args.seed,
        epochs: args.epochs,
        steps_per_epoch: args.steps_per_epoch,
        objects_per_batch: args.objects_per_batch,
        points_per_cloud: args.points,
        grasps_per_object: args.grasps_per_object,
        learning_rate: args.lr,
        checkpoint_every: 1,
        progress: !args.quiet,
        yaw_augmentation: !args.no_augmentation,
        cosine_decay: !args.constant_lr,
        validation_batches: if val_set.objects.is_empty() { 0 } else { 4 },
    };
    let run_dir = args
        .run_dir
        .clone()
        .unwrap_or_else(|| args.out.with_extension("run"));
    let validation: Option<&dyn grasp_priors::GraspDataset> = if val_set.objects.is_empty() {
        None
    } else {
        Some(&val_set)
    };
    let report = match args.prior {
        PriorChoice::Graspgen => {
            let config = GraspGenConfig {
                kappa,
                ..read_config(args.config.as_deref())?
            };
            fit::<EpsNet>(
                &train_set,
                validation,
                &config,
                &run,
                &run_dir,
                &args.out,
                args.init.as_deref(),
            )?
        }
        PriorChoice::Discriminator => {
            let config = DiscriminatorConfig {
                kappa,
                ..read_config(args.config.as_deref())?
            };
            fit::<Discriminator>(
                &train_set,
                validation,
                &config,
                &run,
                &run_dir,
                &args.out,
                args.init.as_deref(),
            )?
        }
        PriorChoice::Dagdiff => {
            let config = DagDiffConfig {
                kappa,
                ..read_config(args.config.as_deref())?
            };
            fit::<ScoreNet>(
                &train_set,
                validation,
                &config,
                &run,
                &run_dir,
                &args.out,
                args.init.as_deref(),
            )?
        }
    };
    let means = report.epoch_means();
    let plot = args.out.with_extension("loss.png");
    draw_loss(&report, &plot)?;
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
        run_dir.display()
    );
    Ok(())
}

fn fit<M: TrainingLoss>(
    train_set: &dyn grasp_priors::GraspDataset,
    validation: Option<&dyn grasp_priors::GraspDataset>,
    config: &M::Config,
    run: &TrainConfig,
    run_dir: &Path,
    out: &Path,
    init: Option<&Path>,
) -> Result<TrainReport, String> {
    let (model, report) = match init {
        Some(init) => train_warm_started::<M>(
            train_set,
            validation,
            config,
            run,
            run_dir,
            &Checkpoint::at(init),
        ),
        None => train_validated::<M>(train_set, validation, config, run, run_dir),
    }
    .map_err(|e| e.to_string())?;
    Checkpoint::at(out)
        .save(&model, config)
        .map_err(|e| e.to_string())?;
    Ok(report)
}

fn read_config<C: serde::de::DeserializeOwned + Default>(path: Option<&Path>) -> Result<C, String> {
    let Some(path) = path else {
        return Ok(C::default());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The loss curve on a log scale: every step's loss (grey), epoch means (blue) and the
/// held-out loss (orange), with title, axis labels and legend; the CSV has the numbers.
fn draw_loss(report: &TrainReport, path: &Path) -> Result<(), String> {
    let steps_per_epoch = report.history.iter().map(|s| s.step + 1).max().unwrap_or(1) as f64;
    let x = |epoch: usize, step: usize| epoch as f64 + step as f64 / steps_per_epoch;
    if report.history.is_empty() {
        return Ok(());
    }
    // Non-positive or non-finite losses cannot sit on the log axis; LinePlot leaves them out.
    let steps = report
        .history
        .iter()
        .map(|s| (x(s.epoch, s.step), s.loss as f64));
    let means = report
        .epoch_means()
        .into_iter()
        .enumerate()
        .map(|(e, m)| (e as f64 + 0.5, m));
    let held_out = report
        .validation
        .iter()
        .map(|v| (v.epoch as f64 + 1.0, v.loss as f64));
    let plot = LinePlot::new(&format!("training loss ({} epochs)", report.epochs_done))
        .x_label("epoch")
        .y_label("loss")
        .log_y(true)
        .add(Series::new("train", steps).colour(RGBColor(170, 170, 170)))
        .add(
            Series::new("epoch mean", means)
                .colour(RGBColor(0, 90, 200))
                .width(2)
                .markers(true),
        )
        .add(
            Series::new("held-out", held_out)
                .colour(RGBColor(230, 120, 0))
                .width(2)
                .markers(true),
        );
    match plot.save(path, (800, 500)) {
        Ok(_) | Err(PlotError::Empty { .. }) => Ok(()),
        Err(e) => Err(e.to_string()),
    }
}
