//! `steer2grasp generate`: grasps (or grasp pairs) for a scene, as a JSON run record.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use grasp_priors::Weights;
use grasp_steer::output::Arm;
use grasp_steer::{Method, RunOutput, Steer2Grasp, SteerConfig, SteerError, load_scene};

/// Arguments of `steer2grasp generate`. Every configuration knob can come from `--config` and be
/// overridden by its own option.
#[derive(Args)]
pub struct GenerateArgs {
    /// A scene file (.toml/.json) or a built-in scene name (single_arm_shelf, dual_arm_box).
    #[arg(long)]
    scene: String,
    /// One arm (GraspGen-style prior) or two (DAGDiff-style prior).
    #[arg(long, value_enum, default_value = "single")]
    arm: Arm,
    /// How grasps are produced.
    #[arg(long, value_enum, default_value = "fk")]
    method: Method,
    /// Where the run record goes (written atomically).
    #[arg(long)]
    out: PathBuf,
    /// The prior's weights (FILE.bpk + FILE.json from `steer2grasp train`); default: shipped.
    #[arg(long)]
    weights: Option<PathBuf>,
    /// The discriminator's weights for single-arm ranking; default: shipped.
    #[arg(long)]
    discriminator: Option<PathBuf>,
    /// A (partial) TOML steer config over the arm's defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Number of grasps N.
    #[arg(long)]
    n: Option<usize>,
    /// Seed (prior noise, resampling, rejuvenation, IK starts, cloud sampling).
    #[arg(long)]
    seed: Option<u64>,
    /// Temperature τ.
    #[arg(long)]
    tau: Option<f64>,
    /// Rejuvenation size γ.
    #[arg(long)]
    gamma: Option<f64>,
    /// Steering levels 𝒯_s, comma-separated (e.g. 8,6,4,2); `none` for ESS-triggered only.
    #[arg(long)]
    steps: Option<String>,
    /// Also resample whenever ESS/N falls below this (reweights at every level).
    #[arg(long)]
    ess_threshold: Option<f64>,
    /// Resampling scheme: multinomial, stratified, systematic, residual, ssp.
    #[arg(long)]
    resampling: Option<String>,
    /// M of the oversampling baseline.
    #[arg(long)]
    oversample_m: Option<usize>,
    /// Surface points when the scene has no cloud.
    #[arg(long)]
    cloud_points: Option<usize>,
    /// A TOML reward config (weights, scales, bottom_k) replacing the config's `reward`.
    #[arg(long)]
    reward: Option<PathBuf>,
    /// Leave the (non-deterministic) `timing` object out, so equal seeds give identical files.
    #[arg(long)]
    no_timing: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn bad(field: &str, expected: &str, value: &str) -> SteerError {
    SteerError::config(field, expected, value)
}

/// The configuration: the arm's defaults, then `--config`, then the individual options.
fn config(args: &GenerateArgs) -> Result<SteerConfig, SteerError> {
    let base = match args.arm {
        Arm::Single => SteerConfig::single_arm(),
        Arm::Dual => SteerConfig::dual_arm(),
    };
    let mut c = match &args.config {
        Some(p) => SteerConfig::load(p, &base)?,
        None => base,
    };
    if let Some(v) = args.n {
        c.n = v;
    }
    if let Some(v) = args.seed {
        c.seed = v;
    }
    if let Some(v) = args.tau {
        c.tau = v;
    }
    if let Some(v) = args.gamma {
        c.gamma = v;
    }
    if let Some(s) = &args.steps {
        c.steps = if s.trim() == "none" {
            Vec::new()
        } else {
            s.split(',')
                .map(|x| {
                    x.trim()
                        .parse::<usize>()
                        .map_err(|_| bad("steps", "comma-separated levels", s))
                })
                .collect::<Result<_, _>>()?
        };
    }
    if let Some(v) = args.ess_threshold {
        c.ess_threshold = Some(v);
    }
    if let Some(s) = &args.resampling {
        c.resampling = s.parse().map_err(|e: smc_core::resample::UnknownScheme| {
            bad("resampling", "a scheme name", &e.0)
        })?;
    }
    if let Some(v) = args.oversample_m {
        c.oversample_m = v;
    }
    if let Some(v) = args.cloud_points {
        c.cloud_points = v;
    }
    if let Some(p) = &args.reward {
        c.reward = grasp_core::reward::RewardConfig::load(p)?;
    }
    Ok(c)
}

/// Runs `steer2grasp generate`.
pub fn exec(args: &GenerateArgs) -> Result<(), String> {
    run(args).map_err(|e| e.to_string())
}

fn run(args: &GenerateArgs) -> Result<(), SteerError> {
    let config = config(args)?;
    let scene = load_scene(&args.scene)?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} steps {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_message(format!(
            "{} {}",
            args.method,
            scene.spec().name.clone().unwrap_or_default()
        ));
        b
    };
    let hook_bar = bar.clone();
    let hook = Arc::new(move |done: usize, total: usize| {
        hook_bar.set_length(total as u64);
        hook_bar.set_position(done as u64);
    });
    let seed = config.seed;
    let out: RunOutput = match args.arm {
        Arm::Single => Steer2Grasp::single(scene)
            .prior(Weights::from_option(args.weights.as_deref()))
            .discriminator(Weights::from_option(args.discriminator.as_deref()))
            .method(args.method)
            .config(config)
            .on_step(hook)
            .run(seed)?,
        Arm::Dual => Steer2Grasp::dual(scene)
            .prior(Weights::from_option(args.weights.as_deref()))
            .method(args.method)
            .config(config)
            .on_step(hook)
            .run(seed)?,
    };
    bar.finish_and_clear();
    out.write(&args.out, !args.no_timing)?;
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }
    let s = &out.summary;
    let total = out.timing.as_ref().map_or(0.0, |t| t.total_ms);
    println!(
        "{} {}: {} of {} grasps, reachable {:.0}%, collision-free {:.0}%, feasible {:.0}%, {:.0} ms -> {}",
        out.method,
        out.scene.name,
        s.count,
        out.requested,
        100.0 * s.reachable,
        100.0 * s.collision_free,
        100.0 * s.feasible,
        total,
        args.out.display()
    );
    Ok(())
}
