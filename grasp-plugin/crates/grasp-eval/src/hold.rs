//! SR_hold for returned grasps: the physics hold test (`grasp_physics`, paper Sec. V-C: the
//! object and gripper(s) only, no obstacles, 3 N pulls along ±x, ±y, ±z of the object frame,
//! success if the centre of mass stays within 5 cm), run on world-frame poses converted to the
//! object frame. The steering adapter calls [`HoldOracle`] to fill [`super::GraspOutcome::hold`].

use nalgebra::Isometry3;

use super::case::EvalScene;
use super::error::EvalError;
use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, hold_test_batch, hold_test_batch_dual};

/// Runs hold tests for one scene's object.
#[derive(Debug, Clone)]
pub struct HoldOracle {
    body: HoldObject,
    world_to_object: Isometry3<f64>,
    gripper: Gripper,
    config: HoldConfig,
}

impl HoldOracle {
    /// Prepares the scene's object (its mesh, mass and centre of mass) for `gripper`.
    pub fn new(case: &EvalScene, gripper: Gripper, config: HoldConfig) -> Result<Self, EvalError> {
        config
            .validate()
            .map_err(|e| EvalError::Input(format!("hold config: {e}")))?;
        let o = &case.object;
        let body = HoldObject::from_object(o, o.mass(), Some(o.center_of_mass()))
            .map_err(|e| EvalError::Input(format!("scene {}: hold object: {e}", case.id)))?;
        Ok(HoldOracle {
            body,
            world_to_object: case.object_to_world.inverse(),
            gripper,
            config,
        })
    }

    /// Hold results of single-arm grasps given as gripper poses in the world. A grasp whose
    /// simulation cannot be set up (a non-finite pose) fails, as in the dataset labeller.
    pub fn hold_single(&self, world_poses: &[Isometry3<f64>]) -> Vec<bool> {
        let local: Vec<_> = world_poses
            .iter()
            .map(|p| self.world_to_object * p)
            .collect();
        hold_test_batch(&self.body, &self.gripper, &local, &self.config)
            .into_iter()
            .map(|r| r.is_ok_and(|h| h.success))
            .collect()
    }

    /// Hold results of dual-arm grasp pairs (both grippers hold at once).
    pub fn hold_pairs(&self, world_pairs: &[[Isometry3<f64>; 2]]) -> Vec<bool> {
        let local: Vec<[Isometry3<f64>; 2]> = world_pairs
            .iter()
            .map(|[a, b]| [self.world_to_object * a, self.world_to_object * b])
            .collect();
        hold_test_batch_dual(
            &self.body,
            [&self.gripper, &self.gripper],
            &local,
            &self.config,
        )
        .into_iter()
        .map(|r| r.is_ok_and(|h| h.success))
        .collect()
    }
}
