//! [`EvalScene`]: one evaluation scene, with the object it contains as a solid in its own frame
//! (for antipodal sampling and the hold test, which both work in the object frame).

use nalgebra::{Isometry3, Translation3};

use super::error::EvalError;
use grasp_core::object::{BoxParams, CylinderParams, Object, ObjectSpec, SphereParams};
use grasp_core::scene::{ObjectGeometry, Scene};
use grasp_train::data::pipeline::ArmKind;

/// A scene to evaluate methods on.
#[derive(Debug, Clone)]
pub struct EvalScene {
    /// Unique id (the key in `results.jsonl`).
    pub id: String,
    /// Single or dual arm.
    pub arm: ArmKind,
    /// The compiled scene (robots, obstacles, object).
    pub scene: Scene,
    /// The object as a closed mesh with density, in the object frame.
    pub object: Object,
    /// The procedural spec the object was built from, if any.
    pub object_spec: Option<ObjectSpec>,
    /// Pose of the object frame in the world: `world = object_to_world * object`.
    pub object_to_world: Isometry3<f64>,
}

impl EvalScene {
    /// Wraps a scene whose object is procedural or a primitive (box, cylinder, sphere).
    /// Primitives in scene files are centred on their pose, procedural objects stand on z = 0 of
    /// their frame, so for a primitive the object frame sits half a height below the pose.
    pub fn from_scene(
        id: &str,
        arm: ArmKind,
        scene: Scene,
        density: f64,
    ) -> Result<Self, EvalError> {
        let o = scene.object();
        let (spec, drop) = match &o.geometry {
            ObjectGeometry::Box { half_extents: h } => (
                ObjectSpec::Box(BoxParams {
                    size: [2.0 * h.x, 2.0 * h.y, 2.0 * h.z],
                }),
                h.z,
            ),
            ObjectGeometry::Cylinder { radius, height } => (
                ObjectSpec::Cylinder(CylinderParams {
                    radius: *radius,
                    height: *height,
                    segments: 48,
                }),
                0.5 * height,
            ),
            ObjectGeometry::Sphere { radius } => (
                ObjectSpec::Sphere(SphereParams {
                    radius: *radius,
                    segments: 48,
                    rings: 16,
                }),
                *radius,
            ),
            ObjectGeometry::Procedural { spec, .. } => (spec.clone(), 0.0),
            ObjectGeometry::Mesh { path, .. } => {
                return Err(EvalError::Input(format!(
                    "scene {id}: object mesh {} is not supported for evaluation yet (needs a closed procedural or primitive object)",
                    path.display()
                )));
            }
        };
        let object = Object::from_spec(&spec, density)
            .map_err(|e| EvalError::Input(format!("scene {id}: object: {e}")))?;
        let object_to_world = o.pose * Translation3::new(0.0, 0.0, -drop);
        Ok(EvalScene {
            id: id.to_owned(),
            arm,
            scene,
            object,
            object_spec: Some(spec),
            object_to_world,
        })
    }

    /// Number of arms (1 or 2).
    pub fn arms(&self) -> usize {
        match self.arm {
            ArmKind::Single => 1,
            ArmKind::Dual => 2,
        }
    }
}
