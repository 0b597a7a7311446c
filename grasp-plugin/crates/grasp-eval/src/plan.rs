//! One evaluation run as the `eval` command describes it: the scene set (large-scale scenes of
//! Sec. V-B generated for this shard, or the curated scenes), the methods and their runners
//! (Sec. V-A's baselines and the steered methods, with optional weights and steer config), and
//! the suite that runs them into a resumable run directory. The command line only fills in an
//! [`EvalPlan`].
//!
//! The output directory is a [`RunFolder`]: one process writes it at a time (`.lock`), and its
//! `inputs.json` records the plan's inputs ([`plan_inputs`]). A rerun with other inputs is
//! refused naming them, unless [`EvalPlan::force_new`] moves the old run aside.
//!
//! May depend on the sibling modules of the suite ([`crate::suite`], [`crate::large_scale`],
//! [`crate::curated`], the runners) and on `grasp-steer` / `grasp-priors` for configs and weights.

use std::path::{Path, PathBuf};

use grasp_core::io::run_folder::{Inputs, RunFolder, fnv1a64_hex};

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
    /// Start afresh in an output directory that holds a run of other inputs: move its files
    /// into `<out>.old-<k>`. Without it such a directory is refused.
    pub force_new: bool,
}

/// What a run's records depend on: suite, arm, robot, methods, scene and object counts, `n`,
/// shard, seed, hold test, and the steer config and weight descriptions by path and content
/// (a weight description holds its tensor file's checksum). The fingerprint of `plan.out`.
pub fn plan_inputs(a: &EvalPlan, methods: &[String], n: usize) -> Result<Inputs, String> {
    let file_id = |p: Option<&Path>| -> Result<String, String> {
        match p {
            None => Ok("default".into()),
            Some(p) => std::fs::read(p)
                .map(|b| format!("{} (fnv1a64 {})", p.display(), fnv1a64_hex(&b)))
                .map_err(|e| format!("{}: {e}", p.display())),
        }
    };
    let meta = |w: &Option<PathBuf>| w.as_ref().map(|p| p.with_extension("json"));
    Ok(Inputs::new()
        .with("suite", format!("{:?}", a.suite))
        .with("arm", a.arm.name())
        .with("robot", &a.robot)
        .with("methods", methods.join(","))
        .with("scenes", a.scenes)
        .with(
            "objects",
            a.objects.map_or("default".into(), |o| o.to_string()),
        )
        .with("n", n)
        .with("shard", a.shard)
        .with("seed", a.seed)
        .with("hold", a.hold)
        .with("config", file_id(a.config.as_deref())?)
        .with(
            "graspgen_weights",
            file_id(meta(&a.graspgen_weights).as_deref())?,
        )
        .with(
            "dagdiff_weights",
            file_id(meta(&a.dagdiff_weights).as_deref())?,
        ))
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
    // Checked before the folder is opened, so a typo does not become the folder's fingerprint.
    if let Some(m) = methods.iter().find(|m| !runner.accepts(m)) {
        return Err(format!(
            "--methods: unknown method `{m}` (known: {}, {})",
            runner.methods().join(", "),
            SamplerRunner::METHODS.join(", ")
        ));
    }
    let folder = RunFolder::open(&a.out, &plan_inputs(a, &methods, n)?, a.force_new)
        .map_err(|e| e.to_string())?;
    if let Some(old) = folder.moved_to() {
        eprintln!(
            "moved the previous run in {} to {}",
            a.out.display(),
            old.display()
        );
    }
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
        shard: Some(shard),
    };
    run_suite(&info, &scenes, &runner, &a.out, a.progress).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::{RESULTS_FILE, read_records};

    /// Two `eval` runs into one `--out` used to duplicate every record (or mix their settings);
    /// the same inputs now resume without rerunning anything, other inputs are refused naming
    /// them, and a second live process is refused by the lock.
    #[test]
    fn a_second_eval_into_one_out_resumes_or_is_refused() {
        let out = std::env::temp_dir().join(format!("s2g-plan-twice-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let plan = EvalPlan {
            suite: Suite::Curated,
            arm: ArmKind::Single,
            robot: "panda".into(),
            methods: "sampler-plain".into(),
            scenes: 1,
            objects: None,
            n: Some(2),
            out: out.clone(),
            shard: Shard::ALL,
            seed: 0,
            hold: false,
            config: None,
            graspgen_weights: None,
            dagdiff_weights: None,
            progress: false,
            force_new: false,
        };
        // A typo in --methods is refused before the folder takes a fingerprint. (The sampler
        // baselines are accepted by name; they used to be refused as unknown.)
        let e = run_plan(&EvalPlan {
            methods: "nope".into(),
            ..plan.clone()
        })
        .unwrap_err();
        assert!(e.contains("unknown method `nope`"), "{e}");
        assert!(!out.join(grasp_core::io::run_folder::INPUTS_FILE).exists());
        let first = run_plan(&plan).unwrap();
        assert_eq!(first.ran, 1);
        let again = run_plan(&plan).unwrap();
        assert_eq!((again.ran, again.skipped), (0, 1));
        assert_eq!(read_records(&out.join(RESULTS_FILE)).unwrap().len(), 1);
        let e = run_plan(&EvalPlan {
            seed: 1,
            hold: true,
            ..plan.clone()
        })
        .unwrap_err();
        assert!(
            e.contains("seed: was 0, now 1") && e.contains("hold: was false, now true"),
            "{e}"
        );
        let lock = out.join(grasp_core::io::run_folder::LOCK_FILE);
        std::fs::write(&lock, std::process::id().to_string()).unwrap();
        let e = run_plan(&plan).unwrap_err();
        assert!(e.contains("another process"), "{e}");
        std::fs::remove_file(&lock).unwrap();
        std::fs::remove_dir_all(&out).ok();
    }
}
