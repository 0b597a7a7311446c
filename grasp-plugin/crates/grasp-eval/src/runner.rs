//! The plug-in point for methods: [`MethodRunner`]. The steering pipeline (another branch) is
//! adapted to it by implementing `run`; the harness only sees [`GraspOutcome`]s and timings.
//! [`SamplerRunner`] is a real runner available now: the antipodal sampler as a scene-blind
//! "prior" with the paper's three baseline selection rules on top.

use std::time::Instant;

use super::case::EvalScene;
use super::hold::HoldOracle;
use super::outcome::GraspOutcome;
use super::sampler::{SamplerConfig, SceneEvaluator, candidates};
use grasp_core::reward::EvaluatorOptions;
use grasp_physics::HoldConfig;
use grasp_train::data::pipeline::ArmKind;

/// What one method returned in one scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MethodOutput {
    /// The returned grasps (pairs), already evaluated.
    pub grasps: Vec<GraspOutcome>,
    /// End-to-end generation latency (s), excluding evaluation (IK checks, hold tests) done
    /// only to score the method. `None`: the harness uses its wall-clock time of `run`.
    pub generation_seconds: Option<f64>,
    /// The method's own peak memory (bytes) if it tracks it; `None`: the harness records the
    /// process RSS high-water mark (see [`super::memory`]).
    pub peak_memory_bytes: Option<u64>,
}

/// Runs a named method on a scene. Must be deterministic per `(scene, method, n, seed)` for
/// resume and sharding to reproduce an uninterrupted run.
pub trait MethodRunner: Sync {
    /// The methods this runner knows, in table order (what `--methods all` means).
    fn methods(&self) -> Vec<String>;

    /// Whether `method` can be asked for by name: those of [`MethodRunner::methods`] unless a
    /// runner knows more than `all` runs.
    fn accepts(&self, method: &str) -> bool {
        self.methods().iter().any(|m| m == method)
    }

    /// Runs `method` on `scene` asking for `n` grasps (pairs) with `seed`. An `Err` is recorded
    /// for that (scene, method) and retried on resume.
    fn run(
        &self,
        scene: &EvalScene,
        method: &str,
        n: usize,
        seed: u64,
    ) -> Result<MethodOutput, String>;
}

/// Antipodal candidates evaluated in the scene, selected by the baseline rules of paper Sec. V-A:
/// `sampler-plain` (the first `n` of a seeded shuffle), `sampler-reject` (those of the `n` with
/// reward > 0), `sampler-oversample` (`m = 3n` single / `5n` dual, the top `n` by reward).
#[derive(Debug, Clone, Default)]
pub struct SamplerRunner {
    /// Candidate sampler settings.
    pub sampler: SamplerConfig,
    /// Run the physics hold test on the returned grasps (slow; SR_hold is "—" without it).
    pub hold: Option<HoldConfig>,
}

impl SamplerRunner {
    /// The method names.
    pub const METHODS: [&'static str; 3] =
        ["sampler-plain", "sampler-reject", "sampler-oversample"];
}

/// Seeded Fisher–Yates shuffle of `0..n` (SplitMix-style LCG steps; only order matters here).
fn shuffled(n: usize, seed: u64) -> Vec<usize> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut v: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        v.swap(i, rng.random_range(0..=i));
    }
    v
}

impl MethodRunner for SamplerRunner {
    fn methods(&self) -> Vec<String> {
        Self::METHODS.iter().map(|s| s.to_string()).collect()
    }

    fn run(
        &self,
        scene: &EvalScene,
        method: &str,
        n: usize,
        seed: u64,
    ) -> Result<MethodOutput, String> {
        let factor = match (method, scene.arm) {
            ("sampler-plain" | "sampler-reject", _) => 1,
            ("sampler-oversample", ArmKind::Single) => 3,
            ("sampler-oversample", ArmKind::Dual) => 5,
            _ => {
                return Err(format!(
                    "unknown method `{method}` (known: {})",
                    Self::METHODS.join(", ")
                ));
            }
        };
        let start = Instant::now();
        let options = EvaluatorOptions {
            seed,
            ..EvaluatorOptions::default()
        };
        let evaluator = SceneEvaluator::new(scene, &options).map_err(|e| e.to_string())?;
        let gripper = evaluator.gripper().cloned().ok_or("robot has no gripper")?;
        let all = candidates(scene, &gripper, &self.sampler, seed).map_err(|e| e.to_string())?;
        let picked: Vec<_> = shuffled(all.len(), seed)
            .into_iter()
            .take(factor * n)
            .map(|i| all[i].clone())
            .collect();
        let outcomes = evaluator.outcomes(&picked);
        let mut idx: Vec<usize> = (0..picked.len()).collect();
        match method {
            "sampler-reject" => idx.retain(|&i| outcomes[i].feasibility > 0.0),
            "sampler-oversample" => {
                idx.sort_by(|&a, &b| {
                    outcomes[b]
                        .feasibility
                        .total_cmp(&outcomes[a].feasibility)
                        .then(a.cmp(&b))
                });
                idx.truncate(n);
            }
            _ => {}
        }
        let generation_seconds = start.elapsed().as_secs_f64();
        let mut grasps: Vec<GraspOutcome> = idx.iter().map(|&i| outcomes[i].clone()).collect();
        if let Some(cfg) = &self.hold {
            let oracle = HoldOracle::new(scene, gripper, cfg.clone()).map_err(|e| e.to_string())?;
            let held = match scene.arm {
                ArmKind::Single => {
                    oracle.hold_single(&idx.iter().map(|&i| picked[i].poses[0]).collect::<Vec<_>>())
                }
                ArmKind::Dual => oracle.hold_pairs(
                    &idx.iter()
                        .map(|&i| [picked[i].poses[0], picked[i].poses[1]])
                        .collect::<Vec<_>>(),
                ),
            };
            for (g, h) in grasps.iter_mut().zip(held) {
                g.hold = Some(h);
            }
        }
        Ok(MethodOutput {
            grasps,
            generation_seconds: Some(generation_seconds),
            peak_memory_bytes: None,
        })
    }
}
