//! The physics hold test (`grasp_physics`) as the generator's [`HoldTest`].

use nalgebra::Isometry3;

use super::generate::HoldTest;
use grasp_core::object::Object;
use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, hold_test_batch, hold_test_batch_dual};

/// Labels grasps by simulating them (`physics::hold_test_*`); a grasp whose simulation could not
/// be set up (an invalid pose, say) counts as a failure.
#[derive(Debug, Clone, Default)]
pub struct PhysicsHoldTest {
    /// The hold-test protocol.
    pub config: HoldConfig,
}

impl PhysicsHoldTest {
    fn prepare(&self, object: &Object) -> Option<HoldObject> {
        HoldObject::from_object(object, object.mass(), Some(object.center_of_mass())).ok()
    }
}

impl HoldTest for PhysicsHoldTest {
    fn hold_single(
        &self,
        object: &Object,
        gripper: &Gripper,
        poses: &[Isometry3<f64>],
    ) -> Vec<bool> {
        let Some(body) = self.prepare(object) else {
            return vec![false; poses.len()];
        };
        hold_test_batch(&body, gripper, poses, &self.config)
            .into_iter()
            .map(|r| r.is_ok_and(|h| h.success))
            .collect()
    }

    fn hold_pairs(
        &self,
        object: &Object,
        gripper: &Gripper,
        pairs: &[[Isometry3<f64>; 2]],
    ) -> Vec<bool> {
        let Some(body) = self.prepare(object) else {
            return vec![false; pairs.len()];
        };
        hold_test_batch_dual(&body, [gripper, gripper], pairs, &self.config)
            .into_iter()
            .map(|r| r.is_ok_and(|h| h.success))
            .collect()
    }
}
