//! One evaluation run as the `eval` command describes it: the scene set (large-scale scenes of
//! Sec. V-B generated for this shard, or the curated scenes), the methods and their runners
//! (Sec. V-A's baselines and the steered methods, with optional weights and steer config), and
//! the suite that runs them into a resumable run directory. The command line only fills in an
//! [`EvalPlan`].
//!
//! May depend on the sibling modules of the suite ([`crate::suite`], [`crate::large_scale`],
//! [`crate::curated`], the runners) and on `grasp-steer` / `grasp-priors` for configs and weights.

use std::path::PathBuf;

use grasp_physics::HoldConfig;
use grasp_priors::{EpsNet, ScoreNet, Weights};
use grasp_steer::SteerConfig;
use grasp_train::data::pipeline::ArmKind;

use crate::curated::curated_scenes;
use crate::large_scale::{LargeScaleConfig, generate};
use crate::runner::SamplerRunner;
use crate::steer_runner::{SteerRunner, SuiteRunner};
use crate::suite::{RunInfo, RunSummary, Shard, run_suite};
use crate::{EvalScene, MethodRunner};

/// Which scene set an evaluation runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suite {
    /// Random walled scenes, kept if feasible (paper Sec. V-B).
    LargeScale,
    /// The shipped curated scenes.
    Curated,
}

/// Everything one evaluation run needs.
#[derive(Clone, Debug)]
pub struct EvalPlan {
    /// Which scene set.
    pub suite: Suite,
    /// Single or dual arm.
    pub arm: ArmKind,
    /// Robot model at every base (`panda` or `ur5e`).
    pub robot: String,
    /// `all` or a comma-separated list of method names.
    pub methods: String,
    /// Large-scale: kept scenes per object. Curated: at most this many scenes.
    pub scenes: usize,
    /// Large-scale: objects (default: the paper's count for the arm).
    pub objects: Option<usize>,
    /// Grasps (pairs) per scene (default: 50 single, 100 dual).
    pub n: Option<usize>,
    /// Output directory.
    pub out: PathBuf,
    /// The shard of the scene set this run covers.
    pub shard: Shard,
    /// Run seed (scenes and methods).
    pub seed: u64,
    /// Run the physics hold test on returned grasps.
    pub hold: bool,
    /// A (partial) TOML steer config over the arm's defaults for the steering methods.
    pub config: Option<PathBuf>,
    /// Single-arm ε-network weights (default: shipped).
    pub graspgen_weights: Option<PathBuf>,
    /// Dual-arm score-network weights (default: shipped).
    pub dagdiff_weights: Option<PathBuf>,
    /// Show a progress bar.
    pub progress: bool,
}

/// Runs `plan` into `plan.out` (resuming what is there).
pub fn run_plan(a: &EvalPlan) -> Result<RunSummary, String> {
    let arm = a.arm;
    let robot = a.robot.as_str();
    let shard = a.shard;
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
        Suite::LargeScale => {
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
        Suite::Curated => {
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
            if a.suite == Suite::Curated {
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
    run_suite(&info, &scenes, &runner, &a.out, a.progress).map_err(|e| e.to_string())
}
