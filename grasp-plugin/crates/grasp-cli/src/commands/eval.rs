//! `steer2grasp eval`: run the evaluation suite (large-scale or curated scenes) and
//! `steer2grasp eval merge`: join shard directories.
//!
//! Methods: the pipeline's `plain`, `rejection`, `oversample`, `guidance`, `fk`, `fk-lr` (what
//! `all` means) and the analytic antipodal sampler baselines `sampler-plain`, `sampler-reject`,
//! `sampler-oversample` by name (`grasp_eval::steer_runner::SuiteRunner`).

use std::path::PathBuf;

use clap::{Args, Subcommand, ValueEnum};

use grasp_train::data::pipeline::ArmKind;
use grasp_eval::curated::curated_scenes;
use grasp_eval::large_scale::{LargeScaleConfig, generate};
use grasp_eval::runner::SamplerRunner;
use grasp_eval::steer_runner::{SteerRunner, SuiteRunner};
use grasp_eval::suite::{RunInfo, Shard, merge, run_suite};
use grasp_eval::{EvalScene, MethodRunner};
use grasp_physics::HoldConfig;
use grasp_priors::{EpsNet, ScoreNet, Weights};
use grasp_steer::SteerConfig;

use crate::prelude::ArmChoice;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SuiteChoice {
    /// Random walled scenes, kept if feasible (paper Sec. V-B).
    LargeScale,
    /// The shipped curated scenes.
    Curated,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RobotChoice {
    /// Franka Emika Panda with the Franka Hand.
    Panda,
    /// UR5e with a Robotiq 2F-85.
    Ur5e,
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EvalArgs {
    #[command(subcommand)]
    command: Option<EvalCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand)]
enum EvalCommand {
    /// Join shard directories into one (equal to an unsharded run).
    Merge(MergeArgs),
    /// The ablations of paper Fig. 5 (τ, reward terms, particles, schedule) with FK steering.
    Ablate(super::ablate::AblateArgs),
}

#[derive(Args)]
struct MergeArgs {
    /// Shard run directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory for the merged results.jsonl, run.json and table.md.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct RunArgs {
    /// Which scene set.
    #[arg(long, value_enum, default_value = "large-scale")]
    suite: SuiteChoice,
    /// Single or dual arm.
    #[arg(long, value_enum, default_value = "single")]
    arm: ArmChoice,
    /// Robot at every base (large-scale scenes follow the paper with the Panda).
    #[arg(long, value_enum, default_value = "panda")]
    robot: RobotChoice,
    /// `all` (plain, rejection, oversample, guidance, fk, fk-lr) or a comma-separated list of
    /// method names, which may include sampler-plain, sampler-reject, sampler-oversample.
    #[arg(long, default_value = "all")]
    methods: String,
    /// Large-scale: kept scenes per object (paper: 50). Curated: at most this many scenes.
    #[arg(long, default_value_t = 50)]
    scenes: usize,
    /// Large-scale: objects (default: 18 single-arm, 12 dual-arm as in the paper).
    #[arg(long)]
    objects: Option<usize>,
    /// Grasps (pairs) per scene (paper: 50 single, 100 dual).
    #[arg(long)]
    n: Option<usize>,
    /// Output directory (results.jsonl, run.json, table.md, scenes/).
    #[arg(long, default_value = "eval")]
    out: PathBuf,
    /// Run only shard i of n (scenes at positions p with p mod n = i).
    #[arg(long)]
    shard: Option<String>,
    /// Run seed (scenes and methods).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run the physics hold test on returned grasps (needed for SR_hold; slow).
    #[arg(long)]
    hold: bool,
    /// A (partial) TOML steer config over the arm's defaults for the steering methods, as for
    /// `generate --config` (`n` and the seed still come from `--n` and `--seed`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Single-arm ε-network weights for the prior-based methods, FILE.bpk + FILE.json
    /// (default: shipped). A run directory is not resumed under other weights.
    #[arg(long)]
    graspgen_weights: Option<PathBuf>,
    /// Dual-arm score-network weights, FILE.bpk + FILE.json (default: shipped).
    #[arg(long)]
    dagdiff_weights: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub fn exec(args: &EvalArgs) -> Result<(), String> {
    match &args.command {
        Some(EvalCommand::Merge(m)) => {
            let count = merge(&m.dirs, &m.out).map_err(|e| e.to_string())?;
            println!("merged {count} records into {}", m.out.display());
            Ok(())
        }
        Some(EvalCommand::Ablate(a)) => super::ablate::exec(a),
        None => run(&args.run),
    }
}

fn run(a: &RunArgs) -> Result<(), String> {
    let arm = a.arm.kind();
    let robot = match a.robot {
        RobotChoice::Panda => "panda",
        RobotChoice::Ur5e => "ur5e",
    };
    let shard = match &a.shard {
        Some(s) => s.parse::<Shard>().map_err(|e| e.to_string())?,
        None => Shard::ALL,
    };
    let n = a.n.unwrap_or(match arm {
        ArmKind::Single => 50,
        ArmKind::Dual => 100,
    });
    let hold = a.hold.then(HoldConfig::default);
    // Weights of one's own are loaded once here, so a bad file fails before any scene runs.
    if a.graspgen_weights.is_some() {
        Weights::from_option(a.graspgen_weights.as_deref())
            .load::<EpsNet>()
            .map_err(|e| e.to_string())?;
    }
    if a.dagdiff_weights.is_some() {
        Weights::from_option(a.dagdiff_weights.as_deref())
            .load::<ScoreNet>()
            .map_err(|e| e.to_string())?;
    }
    let mut steer = SteerRunner {
        hold: hold.clone(),
        single_prior: Weights::from_option(a.graspgen_weights.as_deref()),
        dual_prior: Weights::from_option(a.dagdiff_weights.as_deref()),
        ..SteerRunner::default()
    };
    if let Some(path) = &a.config {
        let base = match arm {
            ArmKind::Single => &mut steer.single,
            ArmKind::Dual => &mut steer.dual,
        };
        *base = SteerConfig::load(path, base).map_err(|e| e.to_string())?;
    }
    let runner = SuiteRunner {
        steer,
        sampler: SamplerRunner {
            hold,
            ..SamplerRunner::default()
        },
    };
    let methods = if a.methods == "all" {
        runner.methods()
    } else {
        a.methods
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()
    };
    let (scenes, description): (Vec<EvalScene>, String) = match a.suite {
        SuiteChoice::LargeScale => {
            let mut config = LargeScaleConfig::paper(arm, a.seed);
            config.robot = robot.into();
            config.scenes_per_object = a.scenes;
            if let Some(o) = a.objects {
                config.objects = o;
            }
            let slots: Vec<_> = config
                .slots()
                .into_iter()
                .enumerate()
                .filter(|(p, _)| shard.contains(*p))
                .map(|(_, s)| s)
                .collect();
            eprintln!(
                "generating {} scene slots (shard {}/{}) ...",
                slots.len(),
                shard.index,
                shard.count
            );
            let (kept, dropped) =
                generate(&config, &slots, &a.out.join("scenes")).map_err(|e| e.to_string())?;
            if !dropped.is_empty() {
                eprintln!(
                    "warning: {} slots had no feasible layout in {} attempts: {dropped:?}",
                    dropped.len(),
                    config.max_attempts
                );
            }
            let d = format!(
                "large-scale {} {robot}: {} objects x {} scenes, seed {}",
                arm.name(),
                config.objects,
                config.scenes_per_object,
                a.seed
            );
            (kept.into_iter().map(|(_, c)| c).collect(), d)
        }
        SuiteChoice::Curated => {
            let all = curated_scenes(arm, robot).map_err(|e| e.to_string())?;
            let picked = all
                .into_iter()
                .take(a.scenes)
                .enumerate()
                .filter(|(p, _)| shard.contains(*p))
                .map(|(_, s)| s)
                .collect();
            (
                picked,
                format!("curated {} {robot}, first {}", arm.name(), a.scenes),
            )
        }
    };
    // The title names the steer config file and any weights other than the shipped ones, so a
    // run directory is not resumed under others.
    let weights = match arm {
        ArmKind::Single => &a.graspgen_weights,
        ArmKind::Dual => &a.dagdiff_weights,
    };
    let info = RunInfo {
        title: format!(
            "{} — {} arm, {robot}, N = {n}",
            if a.suite == SuiteChoice::Curated {
                "Curated scenes"
            } else {
                "Large-scale scenes"
            },
            arm.name()
        ) + &a
            .config
            .as_ref()
            .map(|p| format!(", steer config {}", p.display()))
            .unwrap_or_default()
            + &weights
                .as_ref()
                .map(|p| format!(", prior weights {}", p.display()))
                .unwrap_or_default(),
        methods,
        n,
        seed: a.seed,
        scenes: description,
    };
    let summary =
        run_suite(&info, &scenes, &runner, &a.out, !a.quiet).map_err(|e| e.to_string())?;
    println!(
        "{} runs now ({} failed), {} already done; table: {}",
        summary.ran,
        summary.failed,
        summary.skipped,
        a.out.join("table.md").display()
    );
    Ok(())
}
