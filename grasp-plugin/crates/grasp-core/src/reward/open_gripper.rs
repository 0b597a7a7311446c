//! The open gripper against the object: the term and verdict that Eq. 12b leaves out.
//!
//! Eq. 12b measures only the arm's link spheres against the object cloud: the gripper is meant
//! to touch the object. But a grasp is executed by approaching with the jaws open and then
//! closing them, so the palm and both fingers *at the opening width* must be clear of the object;
//! only the volume the fingers sweep while closing (between the two inner faces) may hold it. An
//! independent MuJoCo hold test found that almost every failed FK-steered grasp was an open
//! gripper already inside the object, which Eq. 12b cannot see (issue 26), so steering
//! concentrated particles there.
//!
//! Two judges, one per use:
//! * [`OpenGripper::cloud_clearance`], for the smooth steering term: the smallest signed distance
//!   from an observed cloud point to the palm and finger boxes (negative inside), found exactly
//!   by branch and bound over the cloud's k-d tree. It sees only the observed side.
//! * [`ExactObject::penetrated_by`], for the hard verdict when the scene knows the object's
//!   solid (a primitive or a watertight mesh): parry intersection of the boxes, shrunk by
//!   [`OPEN_GRIPPER_TOLERANCE`], with the object, the same test as the physics hold test's
//!   open-collision check (`docs/physics.md`).
//!
//! May depend on [`crate::robot`] (the gripper's boxes) and [`crate::scene`] (the cloud index,
//! the object's geometry); nothing else.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, Shape, TriMesh};

use crate::robot::{BoxSolid, Gripper, RobotError};
use crate::scene::obstacle::{solid_trimesh, to_dvec, to_pose};
use crate::scene::{CloudIndex, ObjectGeometry, SceneObject};

/// Penetration of the open gripper into the object that the verdicts still accept (m): the
/// physics hold test's `open_collision_tolerance`, so that a grasp the reward calls free is not
/// one the hold test rejects before closing.
pub const OPEN_GRIPPER_TOLERANCE: f64 = 1e-3;

/// Signed distance from `p` to an axis-aligned box (both in the gripper frame): negative inside.
fn box_signed_distance(b: &BoxSolid, p: &Vector3<f64>) -> f64 {
    let q = (p - b.center).abs() - b.half_extents;
    let outside = q.map(|x| x.max(0.0)).norm();
    let inside = q.x.max(q.y).max(q.z).min(0.0);
    outside + inside
}

/// The palm and both fingers of a gripper at one opening width, with a bounding ball per box for
/// pruning.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenGripper {
    solids: [BoxSolid; 3],
    /// Circumscribed radius of each solid.
    radii: [f64; 3],
}

impl OpenGripper {
    /// The gripper's solids at opening `width` (an error outside its opening range).
    pub fn new(gripper: &Gripper, width: f64) -> Result<Self, RobotError> {
        let solids = gripper.solids(width)?;
        Ok(Self {
            radii: solids.map(|s| s.half_extents.norm()),
            solids,
        })
    }

    /// The palm, left finger and right finger boxes (gripper frame).
    pub fn solids(&self) -> &[BoxSolid; 3] {
        &self.solids
    }

    /// Signed distance from a point in the gripper frame to the union of the solids.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        self.solids
            .iter()
            .map(|b| box_signed_distance(b, p))
            .fold(f64::INFINITY, f64::min)
    }

    /// `d_grip`: the smallest signed distance from a cloud point to the solids, with the gripper
    /// frame at `pose` in the cloud's (world) frame. Negative when a point lies inside the palm or
    /// a finger; `+inf` for an empty cloud. Exact: equal to the brute-force minimum.
    pub fn cloud_clearance(&self, cloud: &CloudIndex, pose: &Isometry3<f64>) -> f64 {
        let inv = pose.inverse();
        let centres: [[f64; 3]; 3] = self.solids.map(|s| {
            let c = pose * Point3::from(s.center);
            [c.x, c.y, c.z]
        });
        // Over a node's box, a solid's distance is at least the box-to-centre distance minus the
        // solid's circumscribed radius.
        let bound = |lo: &[f64; 3], hi: &[f64; 3]| {
            centres
                .iter()
                .zip(&self.radii)
                .map(|(c, r)| {
                    let d2: f64 = (0..3)
                        .map(|a| (lo[a] - c[a]).max(c[a] - hi[a]).max(0.0).powi(2))
                        .sum();
                    d2.sqrt() - r
                })
                .fold(f64::INFINITY, f64::min)
        };
        let value =
            |p: &[f64; 3]| self.signed_distance(&(inv * Point3::new(p[0], p[1], p[2])).coords);
        cloud.min_by_bound(bound, value)
    }
}

/// The object as a solid for exact intersection tests, in the world frame.
pub struct ExactObject {
    shape: Box<dyn Shape>,
    pose: Isometry3<f64>,
    /// One point of the object, to catch an object wholly inside a gripper box.
    inner_point: Point3<f64>,
}

impl std::fmt::Debug for ExactObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExactObject")
            .field("pose", &self.pose)
            .finish_non_exhaustive()
    }
}

impl ExactObject {
    /// The object's solid, or `None` when its geometry has none: a mesh that is not watertight
    /// (the cloud judge is used then).
    pub fn new(object: &SceneObject) -> Option<Self> {
        let pose = object.pose;
        let (shape, pose, inner): (Box<dyn Shape>, Isometry3<f64>, Point3<f64>) =
            match &object.geometry {
                ObjectGeometry::Box { half_extents } => (
                    Box::new(Cuboid::new(to_dvec(&Point3::from(*half_extents)))),
                    pose,
                    Point3::origin(),
                ),
                ObjectGeometry::Sphere { radius } => {
                    (Box::new(Ball::new(*radius)), pose, Point3::origin())
                }
                // parry's cylinder axis is local Y; the scene's is local Z.
                ObjectGeometry::Cylinder { radius, height } => (
                    Box::new(Cylinder::new(height / 2.0, *radius)),
                    pose * nalgebra::UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    ),
                    Point3::origin(),
                ),
                ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => {
                    let solid: TriMesh = solid_trimesh(mesh).ok()?;
                    let v = *mesh.vertices.first()?;
                    (Box::new(solid), pose, v)
                }
            };
        Some(Self {
            shape,
            pose,
            inner_point: pose * inner,
        })
    }

    /// Whether a solid `shape` at `pose` (world) touches the object: their surfaces intersect,
    /// the shape's `vertex` (in its own frame) is inside the object, or the object is inside the
    /// shape.
    pub fn touches(&self, shape: &dyn Shape, pose: &Isometry3<f64>, vertex: &Point3<f64>) -> bool {
        let hit = intersection_test(&to_pose(pose), shape, &to_pose(&self.pose), &*self.shape)
            .map_or(true, |i| i.intersecting);
        hit || self
            .shape
            .contains_local_point(to_dvec(&(self.pose.inverse() * (pose * vertex))))
            || shape.contains_local_point(to_dvec(&(pose.inverse() * self.inner_point)))
    }

    /// Whether the open gripper at `pose` (world) penetrates the object by more than `tolerance`:
    /// a box shrunk by the tolerance [`touches`](Self::touches) it.
    pub fn penetrated_by(
        &self,
        gripper: &OpenGripper,
        pose: &Isometry3<f64>,
        tolerance: f64,
    ) -> bool {
        gripper.solids.iter().any(|b| {
            let h = b.half_extents.map(|x| (x - tolerance).max(1e-6));
            let box_pose = pose * Translation3::from(b.center);
            let cuboid = Cuboid::new(to_dvec(&Point3::from(h)));
            self.touches(&cuboid, &box_pose, &Point3::from(h))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_distance_is_signed_euclidean() {
        let b = BoxSolid {
            center: Vector3::new(1.0, 0.0, 0.0),
            half_extents: Vector3::new(0.5, 0.5, 0.5),
        };
        assert!((box_signed_distance(&b, &Vector3::new(1.0, 0.0, 0.0)) + 0.5).abs() < 1e-15);
        assert!((box_signed_distance(&b, &Vector3::new(2.5, 0.0, 0.0)) - 1.0).abs() < 1e-15);
        let corner = box_signed_distance(&b, &Vector3::new(2.5, 1.5, 0.0));
        assert!((corner - 2f64.sqrt()).abs() < 1e-15);
        assert!((box_signed_distance(&b, &Vector3::new(1.4, 0.1, 0.0)) + 0.1).abs() < 1e-15);
    }
}
