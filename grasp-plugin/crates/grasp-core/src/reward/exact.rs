//! Exact collision verdicts on the robots' collision meshes (issue 26, item 2), for the final
//! verdicts behind the Coll and CS metrics of Sec. V-C.
//!
//! The spheres of Eqs. 11–13 are a smooth, cheap stand-in that the steering needs thousands of
//! times per run; a verdict is needed once per returned grasp, and it must agree with the real
//! geometry. Here each arm link is the convex hull of its published collision mesh
//! ([`crate::robot::meshes`]; a hull contains the mesh, so a hull that is clear proves the mesh
//! clear), the gripper is its palm and finger boxes at the approach opening, and the tests are
//! parry intersection tests against the scene's obstacle shapes, the object's solid, the arm's own
//! non-adjacent parts and the other arm. A part wholly inside a solid obstacle touches no surface,
//! so a vertex of each part is also tested for containment.
//!
//! Self pairs: parts two or more chain frames apart, minus the pairs that already touch at the
//! robot's home configuration (structural contact, as MoveIt's "default" collisions). The link
//! hulls of the base frame do not move and are left out of the obstacle test, as the spheres are
//! in `d_env` (a base stands on its table).
//!
//! May depend on [`crate::robot`] (FK, meshes, the gripper), [`crate::scene`] (obstacles) and
//! [`super::open_gripper`]; nothing else.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Translation3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, Shape};

use super::open_gripper::{ExactObject, OpenGripper};
use crate::robot::{Robot, RobotError, meshes};
use crate::scene::Obstacle;
use crate::scene::obstacle::{to_dvec, to_pose};

/// What decided a verdict (written into run records).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Judge {
    /// Convex hulls of the published collision meshes (and the gripper's boxes).
    MeshHulls,
    /// The collision spheres (no meshes for this robot).
    Spheres,
    /// Link spheres against the object's point cloud (the scene has no solid object).
    SpheresVsCloud,
    /// The open gripper's boxes, shrunk by 1 mm, against the object's solid.
    GripperBoxesVsSolid,
    /// The open gripper's boxes against the object's point cloud (`d_grip > −1 mm`).
    GripperBoxesVsCloud,
    /// The robot has no gripper: nothing to judge.
    NoGripper,
}

/// The judge of each final verdict of one arm (and of the pair, for two arms).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Judges {
    /// `collision_free_env`.
    pub env: Judge,
    /// `collision_free_self`.
    pub self_collision: Judge,
    /// The links' part of `collision_free_object`.
    pub object_links: Judge,
    /// The gripper's part of `collision_free_object`.
    pub object_gripper: Judge,
    /// `collision_free_inter` (dual arm only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub inter: Option<Judge>,
}

/// One rigid part of an arm: a link hull or a gripper box.
#[derive(Clone)]
struct Part {
    shape: Arc<dyn Shape>,
    /// Chain link index for a link hull (its pose comes from FK); `None` for a gripper box.
    link: Option<usize>,
    /// The part's pose in its link frame (links) or in the gripper frame (boxes).
    offset: Isometry3<f64>,
    /// Chain frame the part moves with (the gripper's boxes: the last frame).
    frame: usize,
    /// One vertex of the part in its own frame, for containment tests.
    vertex: Point3<f64>,
}

/// An arm's collision geometry for exact verdicts.
#[derive(Clone)]
pub struct ExactArm {
    parts: Vec<Part>,
    self_pairs: Vec<(usize, usize)>,
}

impl std::fmt::Debug for ExactArm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExactArm")
            .field("parts", &self.parts.len())
            .field("self_pairs", &self.self_pairs)
            .finish()
    }
}

/// An [`ExactArm`] posed at one configuration: every part's world pose.
#[derive(Debug, Clone)]
pub struct PosedArm {
    poses: Vec<Pose>,
    isometries: Vec<Isometry3<f64>>,
}

fn touch(a: &Part, pa: &Pose, b: &dyn Shape, pb: &Pose) -> bool {
    // An unsupported pair would be a bug in the shape set; calling it a collision is the safe
    // verdict.
    intersection_test(pa, &*a.shape, pb, b).map_or(true, |i| i.intersecting)
}

impl ExactArm {
    /// The exact model of `robot`, its gripper open at `opening`; `None` when there are no
    /// collision meshes for the robot: a user's URDF robot brings its own
    /// ([`Robot::collision_description`]; one without any is judged on its spheres), a built-in
    /// robot's are looked up by name in [`meshes::link_meshes`].
    pub fn new(robot: &Robot, opening: f64) -> Result<Option<Self>, RobotError> {
        let links = match robot.collision_description() {
            Some(d) if d.link_meshes.is_empty() => None,
            Some(d) => Some(d.link_meshes.clone()),
            None => meshes::link_meshes(robot.name()),
        };
        let Some(links) = links else {
            return Ok(None);
        };
        let chain = robot.chain();
        let last = chain.num_frames().saturating_sub(1);
        let mut parts = Vec::new();
        for (name, mesh) in &links {
            let Some(index) = chain.link_index(name) else {
                continue;
            };
            let points: Vec<_> = mesh.vertices.iter().map(to_dvec).collect();
            let Some(hull) = ConvexPolyhedron::from_convex_hull(&points) else {
                return Err(RobotError::InvalidConfig {
                    what: "collision mesh",
                    message: format!("the convex hull of {name}'s mesh is degenerate"),
                });
            };
            parts.push(Part {
                shape: Arc::new(hull),
                link: Some(index),
                offset: Isometry3::identity(),
                frame: chain.links()[index].frame,
                vertex: mesh.vertices[0],
            });
        }
        if let Some(g) = robot.gripper() {
            for b in OpenGripper::new(g, opening)?.solids() {
                parts.push(Part {
                    shape: Arc::new(Cuboid::new(to_dvec(&Point3::from(b.half_extents)))),
                    link: None,
                    offset: Isometry3::from(Translation3::from(b.center)),
                    frame: last,
                    vertex: Point3::from(b.half_extents),
                });
            }
        }
        let mut arm = ExactArm {
            parts,
            self_pairs: Vec::new(),
        };
        let home = arm.pose(robot, &Isometry3::identity(), robot.home())?;
        for i in 0..arm.parts.len() {
            for j in i + 1..arm.parts.len() {
                let (a, b) = (&arm.parts[i], &arm.parts[j]);
                if a.frame.abs_diff(b.frame) < 2 {
                    continue;
                }
                if !touch(a, &home.poses[i], &*b.shape, &home.poses[j]) {
                    arm.self_pairs.push((i, j));
                }
            }
        }
        Ok(Some(arm))
    }

    /// The parts' world poses at configuration `q` with the arm's base at `base`.
    pub fn pose(
        &self,
        robot: &Robot,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<PosedArm, RobotError> {
        let links = robot.link_poses(base, q)?;
        let tool = robot.fk_tool(base, q)?;
        let isometries: Vec<Isometry3<f64>> = self
            .parts
            .iter()
            .map(|p| match p.link {
                Some(i) => links[i] * p.offset,
                None => tool * p.offset,
            })
            .collect();
        Ok(PosedArm {
            poses: isometries.iter().map(to_pose).collect(),
            isometries,
        })
    }

    /// Whether a part that moves with `q` touches or lies inside an obstacle.
    pub fn hits_obstacles(&self, posed: &PosedArm, obstacles: &[Obstacle]) -> bool {
        self.parts.iter().enumerate().any(|(i, p)| {
            p.frame != 0
                && obstacles.iter().any(|o| {
                    let (shape, pose) = o.parry_shape();
                    touch(p, &posed.poses[i], shape, pose)
                        || o.signed_distance(&(posed.isometries[i] * p.vertex)) < 0.0
                })
        })
    }

    /// Whether two of the arm's own non-adjacent parts touch (pairs touching at home excluded).
    pub fn hits_itself(&self, posed: &PosedArm) -> bool {
        self.self_pairs.iter().any(|&(i, j)| {
            touch(
                &self.parts[i],
                &posed.poses[i],
                &*self.parts[j].shape,
                &posed.poses[j],
            )
        })
    }

    /// Whether a link (not the gripper: [`ExactObject::penetrated_by`] judges that, with its
    /// tolerance) touches the object's solid.
    pub fn links_hit_object(&self, posed: &PosedArm, object: &ExactObject) -> bool {
        self.parts.iter().enumerate().any(|(i, p)| {
            p.link.is_some() && object.touches(&*p.shape, &posed.isometries[i], &p.vertex)
        })
    }

    /// Whether any part of one arm touches any part of the other.
    pub fn hits_other(&self, posed: &PosedArm, other: &ExactArm, other_posed: &PosedArm) -> bool {
        self.parts.iter().enumerate().any(|(i, p)| {
            other
                .parts
                .iter()
                .enumerate()
                .any(|(j, q)| touch(p, &posed.poses[i], &*q.shape, &other_posed.poses[j]))
        })
    }

    /// Number of self pairs checked.
    pub fn num_self_pairs(&self) -> usize {
        self.self_pairs.len()
    }
}
