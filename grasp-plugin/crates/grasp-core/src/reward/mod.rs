#![warn(missing_docs)]

//! Grasp feasibility rewards (paper Sec. IV-C, Eqs. 11–15): the potentials the steering of
//! Sec. IV-A scores Tweedie estimates with, and the verdicts behind the Reach and Coll metrics
//! of Sec. V-C.
//!
//! May depend on [`crate::robot`] (IK, FK, collision spheres), [`crate::scene`] (obstacles, the
//! cloud index), [`crate::object`] (sampling the object's cloud) and [`crate::weighted`], and on
//! `smc-core` (the [`smc_core::Potential`] trait) and `manifolds` (SE(3) states); not on grasp
//! geometry or on anything learned.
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
//! * `d_grip` (not in the paper): the open gripper's palm and fingers against the object cloud
//!   ([`open_gripper`]), only penetration costs;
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
//! Equation numbers count the numbered equations of `steer2grasp.tex` in order, as in the scene
//! and robot modules and in the equation index of `docs/design.md`.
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
pub mod exact;
pub mod inter_arm;
pub mod open_gripper;
mod options;
mod potential;
pub mod self_collision;
pub mod terms;

pub use arm::{GraspEvaluation, GraspMeasures, Verdicts, resolve_cloud};
pub use cloud::{CloudSource, sample_object_surface};
pub use config::{RewardConfig, RewardConfigError, TermScales, TermWeights};
pub use dual::{DualArmEvaluator, DualEvaluation, DualPlacement};
pub use error::RewardError;
pub use evaluator::{
    ArmPlacement, SingleArmEvaluator, robot_for_placement, robot_for_placement_with,
};
pub use exact::{Judge, Judges};
pub use options::{DEFAULT_IK_STOP_MARGIN, EvaluatorOptions, IkChoice};
pub use self_collision::{
    IgnoreReason, SelfCollisionModel, default_ignored_links, robot_ignored_links,
};
pub use terms::{ArmMeasures, SingleArmTerms};
