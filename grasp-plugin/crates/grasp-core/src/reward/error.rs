//! Errors raised while building a reward evaluator. Evaluation itself never fails: a pose that
//! cannot be evaluated (non-finite) gets the lowest reward and a flag instead, because the
//! steering engine must be able to score every particle.

use std::path::PathBuf;

use super::config::RewardConfigError;
use crate::robot::RobotError;

/// Everything that can be wrong with the inputs of [`super::SingleArmEvaluator`] and
/// [`super::DualArmEvaluator`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RewardError {
    /// A reward weight, scale or `bottom_k` is out of range.
    #[error(transparent)]
    Config(#[from] RewardConfigError),
    /// The reward config text is not valid TOML or has an unknown key or wrong type.
    #[error("reward config: {0}")]
    ConfigSyntax(String),
    /// A reward config file could not be read.
    #[error("{}: cannot read reward config: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error's message.
        message: String,
    },
    /// The IK settings are unusable.
    #[error("ik config: {0}")]
    Ik(RobotError),
    /// The scene has the wrong number of robot placements for this evaluator and no explicit
    /// placement was chosen.
    #[error(
        "{evaluator} evaluator needs {expected} robot placement(s) in the scene, found {found}{hint}"
    )]
    PlacementCount {
        /// `"single-arm"` or `"dual-arm"`.
        evaluator: &'static str,
        /// How many placements it needs.
        expected: usize,
        /// How many the scene has.
        found: usize,
        /// What to do about it.
        hint: &'static str,
    },
    /// An explicit placement index is not in the scene.
    #[error("placement index {index} out of range: the scene has {found} robot placement(s)")]
    PlacementIndex {
        /// The index asked for.
        index: usize,
        /// How many placements the scene has.
        found: usize,
    },
    /// Both arms of a dual-arm evaluator were given the same placement.
    #[error("dual-arm evaluator: both arms use placement {0}")]
    SamePlacement(usize),
    /// A scene placement names a robot model this crate cannot build.
    #[error("robot placement '{placement}': {message}")]
    UnknownRobot {
        /// Placement name in the scene.
        placement: String,
        /// What is wrong (unknown model name, URDF sources needing explicit links, ...).
        message: String,
    },
    /// A base pose has a NaN or infinite component.
    #[error("{what} base pose is not finite")]
    NonFiniteBase {
        /// Which arm (`"single-arm"`, `"arm 0"`, `"arm 1"`).
        what: &'static str,
    },
    /// The robot has no collision spheres, so every clearance term would be vacuous.
    #[error("robot '{0}' has no collision spheres; the clearance terms need them")]
    NoSpheres(String),
    /// The robot's arm (non-gripper) sphere set is empty, so `d_obj` is undefined.
    #[error("robot '{0}' has no arm spheres (only gripper spheres); d_obj needs them")]
    NoArmSpheres(String),
    /// The scene has no point cloud and the cloud source demands one.
    #[error("the scene has no point cloud (use CloudSource::SceneOrSampled or Given)")]
    MissingCloud,
    /// A sampled cloud was asked for with zero points, or a given cloud is empty.
    #[error("the object point cloud would be empty")]
    EmptyCloud,
    /// The object's cloud cannot be sampled from its geometry (e.g. a mesh without triangles).
    #[error("cannot sample the object's surface: {0}")]
    CloudSampling(String),
    /// A warm-start or given joint configuration is unusable (wrong length, non-finite).
    #[error("joint configuration: {0}")]
    WarmStart(RobotError),
    /// The gripper opening used for the gripper spheres is outside the gripper's range.
    #[error("gripper opening: {0}")]
    Opening(RobotError),
}
