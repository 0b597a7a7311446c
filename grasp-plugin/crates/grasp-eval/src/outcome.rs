//! [`GraspOutcome`]: what the evaluation suite needs to know about one returned grasp (or grasp
//! pair). Methods are adapted to it; the suite never looks inside a method.

use serde::{Deserialize, Serialize};

use super::error::EvalError;

/// Which collisions a grasp's arm configuration has (`true` = in collision).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionFlags {
    /// An arm (or gripper) sphere penetrates a scene obstacle.
    pub env: bool,
    /// An arm link (gripper excluded) touches the object.
    pub object: bool,
    /// The arm collides with itself.
    pub self_collision: bool,
    /// Dual arm: the two arms collide with each other (always `false` for a single arm).
    pub inter_arm: bool,
}

impl CollisionFlags {
    /// Any collision at all: the paper's "Coll" counts a grasp once whatever it hits.
    pub fn any(&self) -> bool {
        self.env || self.object || self.self_collision || self.inter_arm
    }
}

/// One grasp (single arm) or grasp pair (dual arm) returned by a method in one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspOutcome {
    /// IK reached the pose within tolerance (dual arm: both arms).
    pub reachable: bool,
    /// Collisions of the configuration the method produced.
    pub collisions: CollisionFlags,
    /// The model-specific grasp quality score (force-closure score, discriminator confidence);
    /// any finite scale, it is min-max normalised per scene before ranking.
    pub quality: f64,
    /// The feasibility score (the reward of Eq. 14/15, or a baseline's own objective); any
    /// finite scale, min-max normalised per scene.
    pub feasibility: f64,
    /// Physics hold test result; `None` when it was not run.
    pub hold: Option<bool>,
    /// Gripper poses in the world, one per arm, as `[x, y, z, qx, qy, qz, qw]`. Optional: only
    /// the diversity measures of the ablations read them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub poses: Vec<[f64; 7]>,
}

impl GraspOutcome {
    /// Reachable and collision-free: the paper's constraint satisfaction.
    pub fn constraint_satisfying(&self) -> bool {
        self.reachable && !self.collisions.any()
    }

    /// Constraint-satisfying and the hold test passed (the paper's "feasibility").
    /// `None` if the grasp is constraint-satisfying but was not hold-tested.
    pub fn feasible_and_held(&self) -> Option<bool> {
        if !self.constraint_satisfying() {
            return Some(false);
        }
        self.hold
    }

    /// Checks that the scores are finite; `context` names the scene and method in the error.
    pub fn validate(&self, context: &str, index: usize) -> Result<(), EvalError> {
        for (field, value) in [("quality", self.quality), ("feasibility", self.feasibility)] {
            if !value.is_finite() {
                return Err(EvalError::Input(format!(
                    "{context}: grasps[{index}].{field} must be finite, got {value}"
                )));
            }
        }
        for (a, pose) in self.poses.iter().enumerate() {
            if let Some(v) = pose.iter().find(|v| !v.is_finite()) {
                return Err(EvalError::Input(format!(
                    "{context}: grasps[{index}].poses[{a}] must be finite, got {v}"
                )));
            }
        }
        Ok(())
    }
}
