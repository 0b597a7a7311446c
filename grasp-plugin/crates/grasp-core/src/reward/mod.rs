#![warn(missing_docs)]

//! Grasp feasibility rewards (paper Sec. IV-C, Eqs. 11–15).
//!
//! A grasp pose (the gripper-base frame in the world, GraspGen convention) is resolved to a joint
//! configuration by multi-start IK; at that configuration the collision spheres give the
//! clearances
//! * `d_env` (Eq. 11): every sphere that moves with `q` (all but the base frame's, gripper
//!   included) against the scene's obstacles;
//! * `d_obj` (Eq. 12b): BottomKMean over the arm's link spheres, gripper excluded, against the
//!   object point cloud;
//! * `d_self`: the closest pair of the arm's own spheres that can separate
//!   ([`self_collision`]);
//! * `d_inter` (Eq. 13, dual arm): every sphere of one arm against every sphere of the other;
//!
//! and the IK residual `e_IK = w_pos e_pos + w_rot e_rot` (Sec. IV-C, "Grasp Reachability",
//! unnumbered). Each becomes a term in
//! `[−1, 1]` via `tanh(d / s)` or `tanh(−e_IK / s_IK)` ([`terms`]); the single-arm reward is their
//! weighted sum (Eq. 14), the dual-arm reward `w_inter r_inter + min over arms` (Eq. 15).
//!
//! [`SingleArmEvaluator`] and [`DualArmEvaluator`] return full breakdowns
//! ([`GraspEvaluation`], [`DualEvaluation`]) with binary verdicts ([`Verdicts`]) and implement
//! [`smc_core::Potential`]. See `docs/rewards.md`.
//!
//! Equation numbers count the numbered equations of `steer2grasp.tex` in order (the scene and
//! robot modules' docs are one lower: their "Eq. 10"/"Eq. 11b" are Eqs. 11/12b here).
//!
//! # Example
//! ```
//! use grasp_core::reward::{ArmPlacement, EvaluatorOptions, SingleArmEvaluator};
//! use grasp_core::scene::builtin;
//! let scene = builtin::load("single_arm_shelf").unwrap();
//! let eval = SingleArmEvaluator::from_scene(&scene, ArmPlacement::Only, &EvaluatorOptions::default()).unwrap();
//! let home_grasp = eval.robot().fk_tool(eval.base(), eval.robot().home()).unwrap();
//! let e = eval.evaluate(&[home_grasp]);
//! assert!(e[0].verdicts.reachable);
//! assert!(e[0].reward.abs() <= eval.bound());
//! ```

mod arm;
pub mod cloud;
pub mod config;
mod dual;
mod error;
mod evaluator;
mod options;
pub mod inter_arm;
mod potential;
pub mod self_collision;
pub mod terms;

pub use arm::{GraspEvaluation, GraspMeasures, Verdicts, resolve_cloud};
pub use cloud::{CloudSource, sample_object_surface};
pub use config::{RewardConfig, RewardConfigError, TermScales, TermWeights};
pub use dual::{DualArmEvaluator, DualEvaluation, DualPlacement};
pub use error::RewardError;
pub use evaluator::{ArmPlacement, SingleArmEvaluator, robot_for_placement};
pub use options::{DEFAULT_IK_STOP_MARGIN, EvaluatorOptions, IkChoice};
pub use self_collision::{IgnoreReason, SelfCollisionModel, default_ignored_links};
pub use terms::{ArmMeasures, SingleArmTerms};
