//! `steer2grasp generate`: grasps (or grasp pairs) for a scene, as a JSON run record.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use grasp_core::reward::RewardError;
use grasp_priors::Weights;
use grasp_steer::output::Arm;
use grasp_steer::{Method, RunOutput, Steer2Grasp, SteerConfig, SteerError, load_scene};

/// Arguments of `steer2grasp generate`. Every configuration knob can come from `--config` and be
/// overridden by its own option. Numeric options take negative numbers as values (`--tau -1`),
/// so that the configuration check, not the flag parser, says what is wrong with them.
#[derive(Args)]
pub struct GenerateArgs {
    /// A scene file (.toml/.json) or a built-in scene name (single_arm_shelf, dual_arm_box);
    /// anything with a `/` or a .toml/.json ending is read as a file.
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
    #[arg(long, allow_negative_numbers = true)]
    n: Option<usize>,
    /// Seed (prior noise, resampling, rejuvenation, IK starts, cloud sampling).
    #[arg(long, allow_negative_numbers = true)]
    seed: Option<u64>,
    /// Temperature τ (at least 1e-6).
    #[arg(long, allow_negative_numbers = true)]
    tau: Option<f64>,
    /// Rejuvenation size γ.
    #[arg(long, allow_negative_numbers = true)]
    gamma: Option<f64>,
    /// Steering levels 𝒯_s, comma-separated and strictly decreasing, each in 1..=T−1 (T = 10
    /// for one arm, 225 for two; e.g. 8,6,4,2); `none` for ESS-triggered only.
    #[arg(long, allow_negative_numbers = true)]
    steps: Option<String>,
    /// Also resample whenever ESS/N falls below this (reweights at every level).
    #[arg(long, allow_negative_numbers = true)]
    ess_threshold: Option<f64>,
    /// Resampling scheme: multinomial, stratified, systematic, residual, ssp.
    #[arg(long)]
    resampling: Option<String>,
    /// M of the oversampling baseline (at least N; only `--method oversample` reads it).
    #[arg(long, allow_negative_numbers = true)]
    oversample_m: Option<usize>,
    /// Surface points when the scene has no cloud.
    #[arg(long, allow_negative_numbers = true)]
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

/// The library's robot-count error advises `ArmPlacement` / `DualPlacement`; on the command
/// line the way out is `--arm` or a scene with the other number of robots.
fn command_line_advice(e: SteerError) -> SteerError {
    match e {
        SteerError::Reward(RewardError::PlacementCount {
            evaluator,
            expected,
            found,
            ..
        }) => SteerError::Reward(RewardError::PlacementCount {
            evaluator,
            expected,
            found,
            hint: if expected == 1 {
                "; use --arm dual for a scene with two robots, or give a scene with one robot"
            } else {
                "; use --arm single for a scene with one robot, or give a scene with two robots"
            },
        }),
        e => e,
    }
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
            .run(seed)
            .map_err(command_line_advice)?,
        Arm::Dual => Steer2Grasp::dual(scene)
            .prior(Weights::from_option(args.weights.as_deref()))
            .method(args.method)
            .config(config)
            .on_step(hook)
            .run(seed)
            .map_err(command_line_advice)?,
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use grasp_steer::SINGLE_ARM_STEPS;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: GenerateArgs,
    }

    /// `steer2grasp generate ARGS…` as the command line parses it.
    fn parse(args: &[&str]) -> Result<GenerateArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("generate").chain(args.iter().copied())).map(|c| c.args)
    }

    fn shelf(extra: &[&str]) -> GenerateArgs {
        let mut args = vec!["--scene", "single_arm_shelf", "--out", "unused.json"];
        args.extend_from_slice(extra);
        parse(&args).unwrap_or_else(|e| panic!("{extra:?}: {e}"))
    }

    #[test]
    fn negative_numbers_are_values_that_the_config_check_refuses() {
        for (extra, field) in [
            (&["--tau", "-1"][..], "tau must be"),
            (&["--tau", "1e-320"][..], "tau must be"),
            (&["--gamma", "-0.5"][..], "gamma must be"),
            (&["--ess-threshold", "-1"][..], "ess_threshold must be"),
        ] {
            let c = config(&shelf(extra)).unwrap();
            let e = c.validate(SINGLE_ARM_STEPS).unwrap_err().to_string();
            assert!(e.contains(field), "{extra:?}: {e}");
        }
        assert_eq!(config(&shelf(&["--tau", "-1"])).unwrap().tau, -1.0);
        // An unsigned count given a negative number is a value error, not an unknown flag.
        let e = parse(&["--scene", "x", "--out", "y", "--n", "-3"])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("-3") && e.contains("--n"), "{e}");
        assert!(!e.contains("unexpected argument"), "{e}");
    }

    #[test]
    fn steps_that_do_not_strictly_decrease_are_refused_by_name() {
        for steps in ["8,8,8", "2,8,4", "8,6,4,2,0", "12,8"] {
            let c = config(&shelf(&["--steps", steps])).unwrap();
            let e = c.validate(SINGLE_ARM_STEPS).unwrap_err().to_string();
            assert!(e.contains("steps must be"), "{steps}: {e}");
        }
        let c = config(&shelf(&["--steps", "9,5,1"])).unwrap();
        c.validate(SINGLE_ARM_STEPS).unwrap();
    }

    #[test]
    fn n_above_the_default_m_is_fine_unless_the_method_oversamples() {
        let c = config(&shelf(&["--n", "151", "--method", "plain"])).unwrap();
        c.validate_for(Method::Plain, SINGLE_ARM_STEPS).unwrap();
        let e = c
            .validate_for(Method::Oversample, SINGLE_ARM_STEPS)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("oversample_m") && e.contains("--oversample-m"),
            "{e}"
        );
    }

    #[test]
    fn a_robot_count_that_does_not_fit_the_arm_names_the_flag() {
        let dir = std::env::temp_dir().join(format!("s2g-generate-arm-{}", std::process::id()));
        let out = dir.join("never.json");
        let out_arg = out.to_str().unwrap();
        for (scene, arm, advice) in [
            ("dual_arm_box", "single", "--arm dual"),
            ("single_arm_shelf", "dual", "--arm single"),
        ] {
            let args =
                parse(&["--scene", scene, "--arm", arm, "--quiet", "--out", out_arg]).unwrap();
            let e = run(&args).unwrap_err().to_string();
            assert!(
                e.contains(advice) && !e.contains("Placement"),
                "{scene} --arm {arm}: {e}"
            );
        }
        assert!(!out.exists());
    }
}
