//! The evaluation suite of paper Sec. V-B/V-C: scenes, metrics, the harness and the ablations.
//! It builds the large-scale and curated scenes of Sec. V-B, measures the metrics of Sec. V-C
//! (with the harmonic-mean ranking behind CS@k), runs the methods of Sec. IV and the baselines
//! of Sec. V-A through one harness, lays out Tables I/II and runs the ablations of Sec. V-D.
//!
//! May depend on `grasp-core` (scenes, objects, robots, rewards, grasp quality), `grasp-steer`
//! (the methods), `grasp-priors` (the weights), `grasp-physics` (the hold test), `grasp-train`
//! (only the data pipeline's arm kind) and `grasp-viz` (the bar chart of a suite's table);
//! never on `grasp-lab` or the command line, which build on it.
//!
//! - [`outcome`]: [`GraspOutcome`], the per-grasp record every method is adapted to.
//! - [`ranking`]: the harmonic-mean ranking of min-max normalised quality and feasibility.
//! - [`metrics`]: Reach, Coll, CS@k, SR_hold, SR_hold+CS@k per scene and averaged.
//! - [`case`]: [`EvalScene`], a scene plus its object in the object frame.
//! - [`sampler`]: antipodal candidates on the scene object, evaluated in the scene.
//! - [`large_scale`]: the random walled scenes of Sec. V-B, kept only if feasible.
//! - [`curated`]: the shipped curated scenes, with the robot model swapped in.
//! - [`hold`]: SR_hold from world poses and the scene object (physics hold test).
//! - [`runner`]: the [`MethodRunner`] trait methods plug into, and a sampling baseline runner.
//! - [`memory`]: what "peak memory" means here (process RSS high-water mark).
//! - [`records`]: the append-only `results.jsonl` log, resume and merge.
//! - [`table`]: the Table I/II markdown layout.
//! - [`steer_runner`]: the steering pipeline's methods (plain … FK + LR) as a [`MethodRunner`].
//! - [`plan`]: one evaluation run as the `eval` command describes it ([`plan::EvalPlan`]).
//! - [`suite`]: the harness (rayon over scenes, progress bar, shards).
//! - [`diversity`]: pose distances and mode counts for the τ ablation.
//! - [`ablation`]: τ, reward-term, particle-count and schedule sweeps.
//!
//! See `docs/eval.md`.

#![warn(missing_docs)]

pub mod ablation;
pub mod case;
pub mod curated;
pub mod diversity;
pub mod error;
pub mod hold;
pub mod large_scale;
pub mod memory;
pub mod metrics;
pub mod outcome;
pub mod plan;
pub mod ranking;
pub mod records;
pub mod runner;
pub mod sampler;
pub mod steer_runner;
pub mod suite;
pub mod table;

#[cfg(test)]
mod fuzz_tests;

pub use case::EvalScene;
pub use error::EvalError;
pub use metrics::{MeanMetrics, SceneMetrics, scene_metrics};
pub use outcome::{CollisionFlags, GraspOutcome};
pub use ranking::Ranking;
pub use runner::{MethodOutput, MethodRunner};
pub use steer_runner::SteerRunner;
