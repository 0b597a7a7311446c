//! The single-arm evaluator: grasp poses → [`GraspEvaluation`]s (Eq. 14 with its breakdown).

use std::sync::Arc;

use nalgebra::Isometry3;
use rayon::prelude::*;

use super::RewardConfig;
use super::arm::{ArmModel, GraspEvaluation, SceneContext, scene_context};
use super::error::RewardError;
use super::exact::Judges;
use super::options::EvaluatorOptions;
use super::self_collision::SelfCollisionModel;
use crate::robot::package_path::PackageSearchPath;
use crate::robot::{IkConfig, Robot, UrdfRobotConfig, builtin};
use crate::scene::{RobotPlacement, RobotSource, Scene};

/// Where the single arm stands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ArmPlacement {
    /// The scene's only robot placement; an error if the scene has zero or several.
    #[default]
    Only,
    /// The scene placement with this index.
    Index(usize),
    /// An explicit base pose, ignoring the scene's placements.
    Base(Isometry3<f64>),
}

/// Builds the robot a scene placement names: a built-in model (`"panda"`, `"ur5e"`), or a user's
/// URDF with the placement's `base_link`, `tip_link`, `srdf`, `spheres`, `gripper`,
/// `gripper_mount`, `home` and `package_path` keys (see [`UrdfRobotConfig`]); `package://` mesh
/// paths are looked up in the scene's `package_path`, then in the `ROS_PACKAGE_PATH`
/// environment variable.
pub fn robot_for_placement(p: &RobotPlacement) -> Result<Robot, RewardError> {
    let ros = std::env::var("ROS_PACKAGE_PATH").ok();
    robot_for_placement_with(p, ros.as_deref())
}

/// [`robot_for_placement`] with an explicit `ROS_PACKAGE_PATH` value (`None`: none) instead of
/// the process environment's.
pub fn robot_for_placement_with(
    p: &RobotPlacement,
    ros_package_path: Option<&str>,
) -> Result<Robot, RewardError> {
    match &p.source {
        RobotSource::Model(name) => {
            builtin::by_name(name).ok_or_else(|| RewardError::UnknownRobot {
                placement: p.name.clone(),
                message: format!(
                    "unknown built-in model '{name}' (known: {})",
                    builtin::NAMES.join(", ")
                ),
            })
        }
        RobotSource::Urdf(path) => {
            let links = p
                .urdf
                .as_ref()
                .and_then(|k| Some((k, k.base_link.clone()?, k.tip_link.clone()?)));
            let Some((keys, base_link, tip_link)) = links else {
                let at = p.urdf.as_ref().map_or(String::new(), |k| {
                    format!("{}: {}: ", k.scene_file, k.field)
                });
                return Err(RewardError::UnknownRobot {
                    placement: p.name.clone(),
                    message: format!(
                        "{at}URDF source {} needs explicit base/tip links: give `base_link` and \
                         `tip_link` (links of the URDF, e.g. \"panda_link0\" and \"panda_link8\"), \
                         or build the Robot and use SingleArmEvaluator::new",
                        path.display()
                    ),
                });
            };
            let config = UrdfRobotConfig {
                urdf: path.clone(),
                base_link,
                tip_link,
                srdf: keys.srdf.clone(),
                spheres: keys.spheres.clone(),
                gripper: keys.gripper.clone(),
                gripper_mount: keys.gripper_mount,
                home: keys.home.clone(),
                packages: PackageSearchPath::new(keys.package_path.clone(), ros_package_path),
            };
            config.load().map_err(|e| RewardError::UnknownRobot {
                placement: p.name.clone(),
                message: format!("{}: {}: {e}", keys.scene_file, keys.field),
            })
        }
    }
}

fn placement_base(
    scene: &Scene,
    placement: ArmPlacement,
) -> Result<(Isometry3<f64>, Option<usize>), RewardError> {
    let found = scene.robots().len();
    match placement {
        ArmPlacement::Base(b) => Ok((b, None)),
        ArmPlacement::Index(i) => scene
            .robots()
            .get(i)
            .map(|r| (r.base, Some(i)))
            .ok_or(RewardError::PlacementIndex { index: i, found }),
        ArmPlacement::Only if found == 1 => Ok((scene.robots()[0].base, Some(0))),
        ArmPlacement::Only => Err(RewardError::PlacementCount {
            evaluator: "single-arm",
            expected: 1,
            found,
            hint: "; choose one with ArmPlacement::Index",
        }),
    }
}

/// The single-arm feasibility reward (paper Eq. 14) with a full breakdown.
///
/// Construction precomputes everything that does not depend on the grasp: the self-collision
/// pair set, sphere radii, the object cloud and its k-d tree. Each evaluation then runs
/// multi-start IK for the pose, chooses a configuration among the starts ([`IkChoice`](super::IkChoice): by
/// default the reachable start with the most clearance), and at the chosen configuration the
/// residuals (recomputed from FK),
/// `d_env`, `d_obj`, `d_self`, the terms and the verdicts.
///
/// **Determinism.** IK starts are seeded from `(options.seed, pose bits)`: the reward is a pure
/// function of the pose for a given seed, independent of batch order and thread count.
///
/// **Non-finite poses** never panic and never give NaN: they get [`GraspEvaluation::worst`]
/// (reward `−single_arm_bound()`, all verdicts false, `non_finite = true`).
#[derive(Debug, Clone)]
pub struct SingleArmEvaluator {
    pub(crate) arm: ArmModel,
    pub(crate) ctx: Arc<SceneContext>,
    placement: Option<usize>,
}

impl SingleArmEvaluator {
    /// An evaluator for `robot` placed by `placement` in `scene`.
    pub fn new(
        robot: Robot,
        scene: &Scene,
        placement: ArmPlacement,
        options: &EvaluatorOptions,
    ) -> Result<Self, RewardError> {
        let (base, index) = placement_base(scene, placement)?;
        let ctx = scene_context(scene, options)?;
        let arm = ArmModel::new(robot, base, options, 0, "single-arm")?;
        Ok(Self {
            arm,
            ctx,
            placement: index,
        })
    }

    /// Like [`SingleArmEvaluator::new`] with the robot built from the scene placement's model
    /// name (see [`robot_for_placement`]). `placement` must not be [`ArmPlacement::Base`].
    pub fn from_scene(
        scene: &Scene,
        placement: ArmPlacement,
        options: &EvaluatorOptions,
    ) -> Result<Self, RewardError> {
        let (_, index) = placement_base(scene, placement)?;
        let Some(index) = index else {
            return Err(RewardError::UnknownRobot {
                placement: "<explicit base>".into(),
                message: "an explicit base pose names no robot model; use SingleArmEvaluator::new"
                    .into(),
            });
        };
        let robot = robot_for_placement(&scene.robots()[index])?;
        Self::new(robot, scene, ArmPlacement::Index(index), options)
    }

    /// Evaluates a batch of grasp poses (gripper-base frame in the world), in parallel; output in
    /// input order.
    pub fn evaluate(&self, poses: &[Isometry3<f64>]) -> Vec<GraspEvaluation> {
        poses
            .par_iter()
            .map_init(
                || self.arm.scratch(),
                |s, p| self.arm.evaluate(&self.ctx, p, None, s),
            )
            .collect()
    }

    /// [`Self::evaluate`] for grasps a run returns: the reward and measures are the same, the
    /// verdicts are the final ones, judged on exact geometry where the robot has collision meshes
    /// and the scene a solid object ([`Self::judges`] says which judge decided each).
    pub fn evaluate_final(&self, poses: &[Isometry3<f64>]) -> Vec<GraspEvaluation> {
        poses
            .par_iter()
            .map_init(
                || self.arm.scratch(),
                |s, p| {
                    let mut e = self.arm.evaluate(&self.ctx, p, None, s);
                    e.verdicts = self.arm.final_verdicts(&self.ctx, &e).0;
                    e
                },
            )
            .collect()
    }

    /// The judge behind each verdict of [`Self::evaluate_final`].
    pub fn judges(&self) -> Judges {
        self.arm.judges(&self.ctx)
    }

    /// Evaluates one pose.
    pub fn evaluate_one(&self, pose: &Isometry3<f64>) -> GraspEvaluation {
        self.arm
            .evaluate(&self.ctx, pose, None, &mut self.arm.scratch())
    }

    /// Evaluates one pose with `warm` tried as the first IK start (local refinement: the
    /// neighbour of an evaluated grasp usually converges from the neighbour's configuration).
    pub fn evaluate_from(
        &self,
        pose: &Isometry3<f64>,
        warm: &[f64],
    ) -> Result<GraspEvaluation, RewardError> {
        self.arm
            .robot
            .chain()
            .check_q(warm)
            .map_err(RewardError::WarmStart)?;
        Ok(self
            .arm
            .evaluate(&self.ctx, pose, Some(warm), &mut self.arm.scratch()))
    }

    /// Evaluates `pose` at a given joint configuration, without IK (the residuals then measure
    /// how far `q` is from realising the pose).
    pub fn evaluate_at(
        &self,
        pose: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<GraspEvaluation, RewardError> {
        self.arm
            .robot
            .chain()
            .check_q(q)
            .map_err(RewardError::WarmStart)?;
        Ok(self
            .arm
            .assess(&self.ctx, pose, q, false, &mut self.arm.scratch()))
    }

    /// Only the rewards (Eq. 14) of a batch, in parallel, into `out` (same length as `poses`;
    /// extra entries on either side are left alone).
    pub fn rewards_into(&self, poses: &[Isometry3<f64>], out: &mut [f64]) {
        out.par_iter_mut().zip(poses.par_iter()).for_each_init(
            || self.arm.scratch(),
            |s, (o, p)| *o = self.arm.evaluate(&self.ctx, p, None, s).reward,
        );
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.arm.robot
    }
    /// The robot's base pose in the world.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.arm.base
    }
    /// The scene placement index the base came from (`None` for an explicit base).
    pub fn placement(&self) -> Option<usize> {
        self.placement
    }
    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.ctx.scene
    }
    /// The reward configuration.
    pub fn config(&self) -> &RewardConfig {
        &self.ctx.config
    }
    /// The IK settings.
    pub fn ik_config(&self) -> &IkConfig {
        self.arm.ik_config()
    }
    /// The self-collision pair set.
    pub fn self_collision(&self) -> &SelfCollisionModel {
        &self.arm.self_model
    }
    /// Number of points in the object cloud the evaluator uses.
    pub fn cloud_len(&self) -> usize {
        self.ctx.cloud_points
    }
    /// The gripper opening of the gripper spheres (m).
    pub fn gripper_opening(&self) -> f64 {
        self.arm.opening
    }
    /// Sum of the single-arm weights: rewards lie in `[−bound, bound]`.
    pub fn bound(&self) -> f64 {
        self.ctx.config.single_arm_bound()
    }
}
