//! Compiled obstacles: parry shapes with cached poses and world bounding boxes.
//!
//! Poses are `nalgebra::Isometry3<f64>` at the public API; parry 0.31 works with glam types,
//! so each obstacle keeps the converted pose (and its inverse) to avoid converting per query.

use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::glamx::{DQuat, DVec3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, HalfSpace, Shape, TriMesh, TriMeshFlags};

use crate::io::mesh::{TriangleMesh, WatertightDefect};

/// Converts a nalgebra point to parry's vector type.
pub(crate) fn to_dvec(p: &Point3<f64>) -> DVec3 {
    DVec3::new(p.x, p.y, p.z)
}

/// Converts a nalgebra isometry to parry's pose type.
pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    let t = iso.translation.vector;
    Pose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A parry triangle mesh usable as a solid: welded, checked for watertightness, re-oriented
/// outward if it was wound inward, with the pseudo-normals (`TriMeshFlags::ORIENTED`) that make
/// inside tests correct for points whose closest feature is an edge or a vertex.
pub(crate) fn solid_trimesh(mesh: &TriangleMesh) -> Result<TriMesh, ObstacleError> {
    if mesh
        .vertices
        .iter()
        .any(|v| !v.iter().all(|c| c.is_finite()))
    {
        return Err(ObstacleError::InvalidGeometry(
            "mesh has non-finite vertices".into(),
        ));
    }
    let mut m = mesh.welded();
    if let Some(d) = m.watertight_defect() {
        return Err(ObstacleError::NotWatertight(d));
    }
    let volume = m.signed_volume();
    if volume.abs() < 1e-18 {
        return Err(ObstacleError::InvalidGeometry(
            "mesh encloses no volume".into(),
        ));
    }
    if volume < 0.0 {
        m.flip_orientation();
    }
    let vertices: Vec<DVec3> = m.vertices.iter().map(to_dvec).collect();
    TriMesh::with_flags(vertices, m.triangles, TriMeshFlags::ORIENTED)
        .map_err(|e| ObstacleError::InvalidGeometry(format!("{e:?}")))
}

/// The geometry of an obstacle, as described to users (sizes in the obstacle's local frame).
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleGeometry {
    /// Box centred at the local origin.
    Box {
        /// Half edge lengths.
        half_extents: Vector3<f64>,
    },
    /// Half-space `{ x : normal · x <= 0 }` in the local frame.
    HalfSpace {
        /// Outward unit normal in the local frame.
        normal: Unit<Vector3<f64>>,
    },
    /// Cylinder along the local Z axis, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Half of the length along Z.
        half_height: f64,
    },
    /// Sphere centred at the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// Closed, outward-oriented triangle mesh (already scaled).
    Mesh {
        /// Number of vertices after welding.
        vertices: usize,
        /// Number of triangles.
        triangles: usize,
    },
}

/// The parry shape behind an obstacle.
#[derive(Clone)]
enum ParryShape {
    Cuboid(Cuboid),
    HalfSpace(HalfSpace),
    Cylinder(Cylinder),
    Ball(Ball),
    Mesh(Box<TriMesh>),
}

/// A named static obstacle with a pose, ready for signed-distance queries.
#[derive(Clone)]
pub struct Obstacle {
    name: String,
    pose: Isometry3<f64>,
    geometry: ObstacleGeometry,
    shape: ParryShape,
    /// Pose of the parry shape (differs from `pose` for cylinders, whose parry axis is Y).
    shape_pose: Pose,
    shape_pose_inv: Pose,
    /// World-space bounding box; `None` for unbounded half-spaces.
    aabb: Option<Aabb>,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .field("pose", &self.pose)
            .field("geometry", &self.geometry)
            .finish_non_exhaustive()
    }
}

/// Why an obstacle could not be built from the given geometry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObstacleError {
    /// A size is zero, negative or not finite, or a normal is zero.
    #[error("invalid obstacle geometry: {0}")]
    InvalidGeometry(String),
    /// The mesh is not closed and consistently oriented.
    #[error("mesh is not watertight: {0}")]
    NotWatertight(WatertightDefect),
}

impl Obstacle {
    fn build(
        name: &str,
        pose: Isometry3<f64>,
        geometry: ObstacleGeometry,
        shape: ParryShape,
    ) -> Self {
        let mut shape_pose = to_pose(&pose);
        if matches!(shape, ParryShape::Cylinder(_)) {
            // parry's cylinder axis is local Y; ours (like URDF's) is local Z. Rotating +90°
            // about X maps Y onto Z.
            let fix =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            shape_pose = to_pose(&(pose * fix));
        }
        let aabb = match &shape {
            ParryShape::HalfSpace(_) => None,
            ParryShape::Cuboid(s) => Some(s.compute_aabb(&shape_pose)),
            ParryShape::Cylinder(s) => Some(s.compute_aabb(&shape_pose)),
            ParryShape::Ball(s) => Some(s.compute_aabb(&shape_pose)),
            ParryShape::Mesh(s) => Some(s.compute_aabb(&shape_pose)),
        };
        Obstacle {
            name: name.to_string(),
            pose,
            geometry,
            shape,
            shape_pose_inv: shape_pose.inverse(),
            shape_pose,
            aabb,
        }
    }

    fn check_positive(what: &str, v: f64) -> Result<(), ObstacleError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ObstacleError::InvalidGeometry(format!(
                "{what} must be positive and finite, got {v}"
            )))
        }
    }

    /// A box with the given half extents, centred at `pose`.
    pub fn new_box(
        name: &str,
        half_extents: Vector3<f64>,
        pose: Isometry3<f64>,
    ) -> Result<Self, ObstacleError> {
        for (i, h) in half_extents.iter().enumerate() {
            Self::check_positive(&format!("half_extents[{i}]"), *h)?;
        }
        let shape = ParryShape::Cuboid(Cuboid::new(DVec3::new(
            half_extents.x,
            half_extents.y,
            half_extents.z,
        )));
        Ok(Self::build(
            name,
            pose,
            ObstacleGeometry::Box { half_extents },
            shape,
        ))
    }

    /// A half-space whose boundary plane passes through `pose`'s origin; `normal` (local frame)
    /// points into free space.
    pub fn new_half_space(
        name: &str,
        normal: Vector3<f64>,
        pose: Isometry3<f64>,
    ) -> Result<Self, ObstacleError> {
        let normal = Unit::try_new(normal, 1e-12)
            .filter(|n| n.iter().all(|c| c.is_finite()))
            .ok_or_else(|| {
                ObstacleError::InvalidGeometry("plane normal must be non-zero and finite".into())
            })?;
        let shape = ParryShape::HalfSpace(HalfSpace::new(DVec3::new(normal.x, normal.y, normal.z)));
        Ok(Self::build(
            name,
            pose,
            ObstacleGeometry::HalfSpace { normal },
            shape,
        ))
    }

    /// A cylinder along `pose`'s local Z axis, with total length `height`.
    pub fn new_cylinder(
        name: &str,
        radius: f64,
        height: f64,
        pose: Isometry3<f64>,
    ) -> Result<Self, ObstacleError> {
        Self::check_positive("radius", radius)?;
        Self::check_positive("height", height)?;
        let half_height = height / 2.0;
        let shape = ParryShape::Cylinder(Cylinder::new(half_height, radius));
        Ok(Self::build(
            name,
            pose,
            ObstacleGeometry::Cylinder {
                radius,
                half_height,
            },
            shape,
        ))
    }

    /// A sphere centred at `pose`'s origin.
    pub fn new_sphere(
        name: &str,
        radius: f64,
        pose: Isometry3<f64>,
    ) -> Result<Self, ObstacleError> {
        Self::check_positive("radius", radius)?;
        Ok(Self::build(
            name,
            pose,
            ObstacleGeometry::Sphere { radius },
            ParryShape::Ball(Ball::new(radius)),
        ))
    }

    /// A closed triangle mesh (vertices in the local frame). The mesh is welded, checked for
    /// watertightness, and re-oriented outward if it was wound inward, because the inside test
    /// relies on outward pseudo-normals.
    pub fn new_mesh(
        name: &str,
        mesh: &TriangleMesh,
        pose: Isometry3<f64>,
    ) -> Result<Self, ObstacleError> {
        let tri = solid_trimesh(mesh)?;
        let geometry = ObstacleGeometry::Mesh {
            vertices: tri.vertices().len(),
            triangles: tri.indices().len(),
        };
        Ok(Self::build(
            name,
            pose,
            geometry,
            ParryShape::Mesh(Box::new(tri)),
        ))
    }

    /// The obstacle's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Pose of the obstacle's local frame in the world.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }

    /// The obstacle's geometry in its local frame.
    pub fn geometry(&self) -> &ObstacleGeometry {
        &self.geometry
    }

    /// World-space bounding box `(mins, maxs)`, or `None` for an unbounded half-space.
    pub fn world_aabb(&self) -> Option<(Point3<f64>, Point3<f64>)> {
        self.aabb.map(|a| {
            (
                Point3::new(a.mins.x, a.mins.y, a.mins.z),
                Point3::new(a.maxs.x, a.maxs.y, a.maxs.z),
            )
        })
    }

    /// A lower bound on the signed distance from `p`, used to skip far obstacles: outside the
    /// world bounding box, the distance to it; inside, minus the distance to the box's nearest
    /// face (a point of the obstacle cannot be deeper than that, since everything beyond the box
    /// is outside the obstacle). `-inf` for half-spaces (no bound).
    #[inline]
    pub fn aabb_lower_bound(&self, p: &Point3<f64>) -> f64 {
        match &self.aabb {
            None => f64::NEG_INFINITY,
            Some(a) => {
                let ex = (a.mins.x - p.x).max(p.x - a.maxs.x);
                let ey = (a.mins.y - p.y).max(p.y - a.maxs.y);
                let ez = (a.mins.z - p.z).max(p.z - a.maxs.z);
                if ex <= 0.0 && ey <= 0.0 && ez <= 0.0 {
                    // Inside: each e is minus the distance to the nearer face on that axis.
                    ex.max(ey).max(ez)
                } else {
                    let (dx, dy, dz) = (ex.max(0.0), ey.max(0.0), ez.max(0.0));
                    (dx * dx + dy * dy + dz * dz).sqrt()
                }
            }
        }
    }

    /// Signed distance from a world point to the obstacle surface: positive outside, negative
    /// inside, zero on the surface. NaN in gives NaN out.
    #[inline]
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            // parry's mesh traversal finds no candidate for a NaN point and would report 0.
            return f64::NAN;
        }
        let local = self.shape_pose_inv.transform_point(to_dvec(p));
        // Ball and half-space give the signed value directly (and the ball's projection
        // divides by zero at its centre); the others project onto the boundary and report
        // whether the point was inside.
        let signed_projection = |proj: parry3d_f64::query::PointProjection| {
            let d = (local - proj.point).length();
            if proj.is_inside { -d } else { d }
        };
        match &self.shape {
            ParryShape::Ball(b) => b.distance_to_local_point(local, false),
            ParryShape::HalfSpace(h) => h.distance_to_local_point(local, false),
            ParryShape::Cuboid(c) => signed_projection(c.project_local_point(local, false)),
            ParryShape::Cylinder(c) => signed_projection(c.project_local_point(local, false)),
            ParryShape::Mesh(m) => signed_projection(m.project_local_point(local, false)),
        }
    }

    /// The parry shape and its pose, for shape-vs-shape queries (e.g. object overlap checks).
    pub fn parry_shape(&self) -> (&dyn Shape, &Pose) {
        let s: &dyn Shape = match &self.shape {
            ParryShape::Cuboid(s) => s,
            ParryShape::HalfSpace(s) => s,
            ParryShape::Cylinder(s) => s,
            ParryShape::Ball(s) => s,
            ParryShape::Mesh(s) => s.as_ref(),
        };
        (s, &self.shape_pose)
    }
}
