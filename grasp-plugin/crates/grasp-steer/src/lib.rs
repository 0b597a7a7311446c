//! Steering grasp diffusion priors at inference time: the product of the project. It holds the
//! Feynman–Kac steering of Sec. IV-A (Eqs. 5–9), the local refinement of Sec. IV-B (Eq. 10) and
//! the baselines of Sec. V-A, among them the dual-arm gradient guidance of Eqs. 16–17, all of
//! them scored by the feasibility rewards of Sec. IV-C.
//!
//! May depend on `smc-core` (the engine), `manifolds` (the pair chart), `grasp-core` (scenes,
//! robots, rewards, grasp geometry) and `grasp-priors` (the priors and their weights); never on
//! physics, training, evaluation or plotting, which build on it.
//!
//! A run takes a scene (robots, obstacles, object), a learned prior ([`grasp_priors::Weights`]:
//! the shipped weights or a user's file; or a user's own model, [`EpsModel`] / [`ScoreModel`],
//! see [`custom`]) and a [`Method`], and returns a [`RunOutput`]: `N`
//! grasps (single arm) or grasp pairs (dual arm), each with its world poses, the chosen IK
//! configuration(s), the reward and every term, the verdicts, a quality score and a rank, plus
//! the sampler's diagnostics.
//!
//! * [`Method::Fk`] is the paper's Feynman–Kac steering (Sec. IV-A): `smc_core::Smc` with the
//!   difference potential (Eq. 7) at temperature `τ`, rewards (Eqs. 14–15) on the engine's
//!   Tweedie estimates, reweighting (Eq. 8) and resampling at the levels `𝒯_s`, and
//!   rejuvenation of duplicates by a tangent perturbation (Eq. 9) — in the single-arm prior's
//!   6-d chart ([`grasp_priors::GraspGenPrior::chart_space`]) or on `(R³ × SO(3))²` for pairs
//!   ([`PairChartSpace`]).
//! * The baselines of Sec. V-A: [`Method::Plain`], [`Method::Rejection`] (only grasps with
//!   every hard verdict satisfied, so usually fewer than `N`) and [`Method::Oversample`] (`M`
//!   samples, the best `N` by reward).
//! * [`Method::Guidance`] (the gradient-guidance baseline, [`guidance`]) and [`Method::FkLr`]
//!   (FK steering followed by the local refinement of Sec. IV-B, [`refine`]).
//! * Ranking: single arm by the discriminator's confidence, dual arm by the analytic dual
//!   force-closure ε-quality ([`DualQuality`]).
//!
//! ```no_run
//! use grasp_steer::{Method, Steer2Grasp, load_scene};
//! let scene = load_scene("dual_arm_box")?;
//! let out = Steer2Grasp::dual(scene).method(Method::Fk).run(0)?;
//! out.write(std::path::Path::new("pairs.json"), true)?;
//! # Ok::<(), grasp_steer::SteerError>(())
//! ```

pub mod builder;
pub mod config;
pub mod custom;
pub mod dual;
pub mod error;
pub mod extra;
pub mod guidance;
pub mod method;
pub mod output;
pub mod quality;
pub mod refine;
pub mod sampling;
mod select;
pub mod single;

/// `docs/steer.md`'s examples ("Your own prior"), compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../../../../docs/steer.md")]
mod steer_md {}

pub use builder::{DualArm, SingleArm, Steer2Grasp, load_scene};
pub use config::{DUAL_ARM_STEPS, MIN_CLOUD_POINTS, SINGLE_ARM_STEPS, SteerConfig};
pub use custom::{EpsModel, LangevinSchedule, ObjectCondition, ScoreModel};
pub use dual::{DualReward, PairChartSpace};
pub use error::SteerError;
pub use extra::{ExtraTerm, PairTerm, PoseTerm};
pub use method::Method;
pub use output::{Arm, GraspRecord, PriorRecord, RunOutput, SCHEMA, Summary, Timing};
pub use quality::DualQuality;
pub use sampling::StepHook;
pub use single::{QualityTerm, SingleReward};
