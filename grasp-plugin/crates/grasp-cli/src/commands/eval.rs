//! `steer2grasp eval`: run the evaluation suite (large-scale or curated scenes) and
//! `steer2grasp eval merge`: join shard directories.
//!
//! Methods: the pipeline's `plain`, `rejection`, `oversample`, `guidance`, `fk`, `fk-lr` (what
//! `all` means) and the analytic antipodal sampler baselines `sampler-plain`, `sampler-reject`,
//! `sampler-oversample` by name (`grasp_eval::steer_runner::SuiteRunner`).

use std::path::PathBuf;

use clap::{Args, Subcommand, ValueEnum};

use grasp_eval::plan::{EvalPlan, Suite, run_plan};
use grasp_eval::suite::{Shard, merge};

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
    /// Start afresh when OUT holds a run of other settings: move its files to OUT.old-K.
    #[arg(long)]
    force_new: bool,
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
    let shard = match &a.shard {
        Some(s) => s.parse::<Shard>().map_err(|e| e.to_string())?,
        None => Shard::ALL,
    };
    let plan = EvalPlan {
        suite: match a.suite {
            SuiteChoice::LargeScale => Suite::LargeScale,
            SuiteChoice::Curated => Suite::Curated,
        },
        arm: a.arm.kind(),
        robot: match a.robot {
            RobotChoice::Panda => "panda",
            RobotChoice::Ur5e => "ur5e",
        }
        .into(),
        methods: a.methods.clone(),
        scenes: a.scenes,
        objects: a.objects,
        n: a.n,
        out: a.out.clone(),
        shard,
        seed: a.seed,
        hold: a.hold,
        config: a.config.clone(),
        graspgen_weights: a.graspgen_weights.clone(),
        dagdiff_weights: a.dagdiff_weights.clone(),
        progress: !a.quiet,
        force_new: a.force_new,
    };
    let summary = run_plan(&plan)?;
    println!(
        "{} runs now ({} failed), {} already done; table: {}",
        summary.ran,
        summary.failed,
        summary.skipped,
        a.out.join("table.md").display()
    );
    Ok(())
}
