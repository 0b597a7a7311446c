//! [`EvaluatorOptions`]: what an evaluator needs besides the robot(s) and the scene (IK and
//! reward settings, seed, cloud source, gripper opening, self-collision list), and
//! [`IkChoice`], how the IK configuration behind Eq. 14's reach term is chosen.
//!
//! A leaf of the reward module: it may depend on the reward config, the cloud source and the
//! robot's IK config, never on the evaluators that read it.

use super::RewardConfig;
use super::cloud::CloudSource;
use super::error::RewardError;
use crate::robot::IkConfig;

/// Everything an evaluator needs besides the robot(s) and the scene. The default is the
/// default IK and reward configs, seed 0, the scene's cloud or 2,048 surface samples, the
/// gripper fully open and the robot's default self-collision list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EvaluatorOptions {
    /// IK settings. Its `seed` is ignored: IK starts are seeded from [`EvaluatorOptions::seed`],
    /// the arm and the pose itself (see [`super::SingleArmEvaluator`]).
    pub ik: IkConfig,
    /// Weights, scales and `bottom_k`.
    pub reward: RewardConfig,
    /// Seed for IK random starts and for surface sampling of the object cloud.
    pub seed: u64,
    /// Where the object point cloud comes from.
    pub cloud: CloudSource,
    /// Gripper opening (m) for the gripper spheres; `None`: fully open (`max_opening`), the
    /// state in which a grasp is approached.
    pub gripper_opening: Option<f64>,
    /// Link-name pairs excluded from `d_self` (rule 6 of [`super::self_collision`]); `None`: the
    /// robot's list from [`super::self_collision::robot_ignored_links`] (a built-in robot's
    /// defaults, a URDF robot's SRDF pairs).
    pub self_collision_ignore: Option<Vec<(String, String)>>,
    /// How the joint configuration is chosen among the IK starts (default: by clearance).
    pub ik_choice: IkChoice,
}

/// Which IK start's configuration an evaluator scores.
///
/// A grasp pose usually has several joint-space solutions (elbow up/down, the Panda's
/// redundant joint); plain multi-start IK returns the first that converges, which may put an
/// elbow in the table while another converged start is clear. Scoring the grasp at a colliding
/// solution when a clear one exists would call an executable grasp infeasible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkChoice {
    /// The first start that meets the IK tolerances, else the smallest residual (the choice of
    /// [`Robot::ik`](crate::robot::Robot::ik)).
    Residual,
    /// Among the starts that end reachable (`reach_pos`/`reach_rot`), the one with the largest
    /// minimum clearance `min(d_env, d_obj_min, d_self)`; the search stops at the first
    /// reachable start whose clearance exceeds `stop_margin` (m), or whose gripper (rather than
    /// an arm link) is the sphere in an obstacle, since the gripper's place is fixed by the
    /// pose. With no reachable start, the smallest residual. `stop_margin = f64::INFINITY`
    /// tries every start whose gripper is clear.
    Clearance {
        /// Clearance (m) above which a reachable start is accepted without trying the rest.
        stop_margin: f64,
    },
}

/// Default [`IkChoice::Clearance`] stop margin: accept the first reachable start that touches
/// nothing. Larger margins buy more clearance with more IK starts per grasp.
pub const DEFAULT_IK_STOP_MARGIN: f64 = 0.0;

impl Default for IkChoice {
    fn default() -> Self {
        IkChoice::Clearance {
            stop_margin: DEFAULT_IK_STOP_MARGIN,
        }
    }
}

impl IkChoice {
    /// Rejects a NaN stop margin (it would make every comparison false and the search run all
    /// starts silently).
    pub fn validate(&self) -> Result<(), RewardError> {
        match self {
            IkChoice::Clearance { stop_margin } if stop_margin.is_nan() => {
                Err(RewardError::Ik(crate::robot::RobotError::InvalidConfig {
                    what: "ik_choice stop_margin",
                    message: "must not be NaN".into(),
                }))
            }
            _ => Ok(()),
        }
    }
}
