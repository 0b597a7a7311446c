//! Final quality scores: the discriminator's confidence for single-arm grasps, the analytic dual
//! force-closure ε-quality for pairs.

use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;

use grasp_core::grasp::antipodal::SolidObject;
use grasp_core::grasp::labels::close_jaws;
use grasp_core::grasp::quality::{QualityModel, grasp_quality};
use grasp_core::io::mesh::box_mesh;
use grasp_core::object::kinds::{CylinderParams, SphereParams};
use grasp_core::object::sweep::translate;
use grasp_core::object::{Object, ObjectSpec};
use grasp_core::robot::Gripper;
use grasp_core::scene::{ObjectGeometry, Scene, TriangleMesh};

/// Dual force closure of grasp pairs on a scene's object, as the data module labels pairs: each
/// gripper closes on the object from fully open ([`close_jaws`]); a pair scores the ε-quality of
/// its four contacts about the centre of mass (torques scaled by half the bounding-box diagonal),
/// and 0 when a gripper collides with the object or a finger touches nothing.
pub struct DualQuality {
    solid: SolidObject,
    object_pose: Isometry3<f64>,
    com: Point3<f64>,
    rho: f64,
    gripper: Gripper,
    model: QualityModel,
}

impl DualQuality {
    /// The scorer for the scene's object and the robots' gripper. Fails (with the reason) when
    /// the object has no closed mesh, e.g. an open mesh file.
    pub fn for_scene(scene: &Scene, gripper: Gripper) -> Result<Self, String> {
        let object = scene.object();
        let mesh = object_mesh(&object.geometry)?;
        let solid = SolidObject::new(&mesh).map_err(|e| format!("object mesh: {e}"))?;
        let body = Object::from_mesh(mesh, 1000.0).map_err(|e| format!("object mesh: {e}"))?;
        let (lo, hi) = body.aabb();
        Ok(DualQuality {
            solid,
            object_pose: object.pose,
            com: body.center_of_mass(),
            rho: (0.5 * (hi - lo).norm()).max(1e-3),
            gripper,
            model: QualityModel::default(),
        })
    }

    /// The ε-quality of one pair of world gripper poses (0 = no dual force closure).
    pub fn score(&self, pair: &[Isometry3<f64>; 2]) -> f64 {
        let to_object = self.object_pose.inverse();
        let mut contacts = Vec::with_capacity(4);
        for pose in pair {
            let local = to_object * pose;
            let o = close_jaws(
                &self.solid,
                &self.gripper,
                &local,
                &self.com,
                self.rho,
                self.model.friction,
                &self.model,
            );
            match o.contacts {
                Some(c) if !o.collides => contacts.extend(c),
                _ => return 0.0,
            }
        }
        let q = grasp_quality(&contacts, &self.com, self.rho, &self.model);
        if q.is_finite() { q } else { 0.0 }
    }

    /// Scores of a batch, in parallel, in input order.
    pub fn scores(&self, pairs: &[[Isometry3<f64>; 2]]) -> Vec<f64> {
        pairs.par_iter().map(|p| self.score(p)).collect()
    }
}

/// A closed mesh of a scene object in its local frame (centred like the scene's primitives).
fn object_mesh(geometry: &ObjectGeometry) -> Result<TriangleMesh, String> {
    let err = |e: grasp_core::object::ObjectError| format!("object mesh: {e}");
    Ok(match geometry {
        ObjectGeometry::Box { half_extents } => box_mesh(*half_extents),
        ObjectGeometry::Cylinder { radius, height } => {
            // The object library builds solids standing on z = 0; scene primitives are centred.
            let mut m = ObjectSpec::Cylinder(CylinderParams {
                radius: *radius,
                height: *height,
                segments: 48,
            })
            .mesh()
            .map_err(err)?;
            translate(&mut m, Vector3::new(0.0, 0.0, -0.5 * height));
            m
        }
        ObjectGeometry::Sphere { radius } => {
            let mut m = ObjectSpec::Sphere(SphereParams {
                radius: *radius,
                segments: 48,
                rings: 16,
            })
            .mesh()
            .map_err(err)?;
            translate(&mut m, Vector3::new(0.0, 0.0, -radius));
            m
        }
        ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => mesh.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Translation3, UnitQuaternion};

    /// A top-down grasp closing along world X of a box of half-height `hz` centred at `c`, the
    /// open palm 5 mm above the box's top face, offset by `(x, y)`.
    fn top_down(c: Vector3<f64>, hz: f64, g: &Gripper, x: f64, y: f64) -> Isometry3<f64> {
        let r = Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let z = c.z + hz + g.palm.center.z + g.palm.half_extents.z + 0.005;
        Isometry3::from_parts(
            Translation3::new(c.x + x, c.y + y, z),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    #[test]
    fn opposite_pinches_close_and_air_does_not() {
        let scene = grasp_core::scene::builtin::load("dual_arm_box").unwrap();
        let g = Gripper::franka_hand();
        let q = DualQuality::for_scene(&scene, g.clone()).unwrap();
        // A small box pinched at both ends would need the scene's own object; use a local one.
        let mesh = box_mesh(Vector3::new(0.03, 0.2, 0.05));
        let q_local = DualQuality {
            solid: SolidObject::new(&mesh).unwrap(),
            object_pose: Isometry3::identity(),
            com: Point3::origin(),
            rho: 0.2,
            gripper: g.clone(),
            model: QualityModel::default(),
        };
        let c = Vector3::zeros();
        let pair = [
            top_down(c, 0.05, &g, 0.0, -0.15),
            top_down(c, 0.05, &g, 0.0, 0.15),
        ];
        assert!(q_local.score(&pair) > 0.0);
        let air = [
            top_down(c, 0.05, &g, 0.5, -0.15),
            top_down(c, 0.05, &g, 0.0, 0.15),
        ];
        assert_eq!(q_local.score(&air), 0.0);
        // The scene's scorer is finite and non-negative on arbitrary poses.
        let s = q.scores(&[pair, air]);
        assert!(s.iter().all(|v| v.is_finite() && *v >= 0.0));
    }
}
