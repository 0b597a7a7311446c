//! The compiled [`Scene`]: robots placements, obstacles ready for signed-distance queries,
//! the object geometry and the observed point cloud with its spatial index.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, Shape, TriMesh};

use super::cloud_index::CloudIndex;
use super::error::SceneError;
use super::file::{SceneFile, ShapeSpec};
use super::obstacle::{Obstacle, ObstacleError, to_dvec, to_pose};
use super::sdf::{self, Clearance, ClearanceError};
use crate::io::cloud::{PointCloud, load_cloud};
use crate::io::mesh::{TriangleMesh, load_mesh};

/// How far (metres) the object may penetrate an obstacle before the scene is rejected; resting
/// contact (an object on a table) shows up as a tiny negative distance from round-off.
pub const OBJECT_PENETRATION_TOLERANCE: f64 = 1e-3;

/// Where a robot's model comes from; interpreted by the robot module.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotSource {
    /// A built-in model name such as `"panda"`.
    Model(String),
    /// A URDF file, resolved against the scene file's directory.
    Urdf(PathBuf),
}

/// A robot instance placed in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPlacement {
    /// Instance name, unique within the scene.
    pub name: String,
    /// Model name or URDF path.
    pub source: RobotSource,
    /// Base pose in the world frame.
    pub base: Isometry3<f64>,
    /// The keys that build a [`RobotSource::Urdf`] robot (links, SRDF, spheres, gripper, home,
    /// package path); `None` for a built-in model.
    pub urdf: Option<super::urdf_placement::UrdfPlacement>,
}

/// The object's geometry in its local frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectGeometry {
    /// Box centred at the origin.
    Box {
        /// Half edge lengths.
        half_extents: Vector3<f64>,
    },
    /// Cylinder along local Z, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full height along Z.
        height: f64,
    },
    /// Sphere centred at the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A triangle mesh (already scaled), not required to be closed.
    Mesh {
        /// The resolved mesh path.
        path: PathBuf,
        /// The scaled mesh.
        mesh: TriangleMesh,
    },
    /// A procedural object-library object: the spec it came from (so that callers can rebuild
    /// an [`crate::object::Object`] with mass properties, or sample antipodal grasps) and the
    /// watertight mesh [`crate::object::ObjectSpec::mesh`] built from it, in the library's frame
    /// (resting face on z = 0, axis +Z).
    Procedural {
        /// The spec as written in the scene file.
        spec: crate::object::ObjectSpec,
        /// The closed, outward-oriented mesh in the object frame.
        mesh: TriangleMesh,
    },
}

impl ObjectGeometry {
    /// The triangle mesh of a mesh or procedural object (`None` for primitives).
    pub fn mesh(&self) -> Option<&TriangleMesh> {
        match self {
            ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => {
                Some(mesh)
            }
            _ => None,
        }
    }
}

/// The object to grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Optional name.
    pub name: Option<String>,
    /// Pose in the world frame.
    pub pose: Isometry3<f64>,
    /// Geometry in the local frame.
    pub geometry: ObjectGeometry,
}

/// A loaded, validated scene, ready for clearance queries.
#[derive(Debug, Clone)]
pub struct Scene {
    spec: SceneFile,
    robots: Vec<RobotPlacement>,
    obstacles: Vec<Obstacle>,
    object: SceneObject,
    cloud: Option<(PointCloud, CloudIndex)>,
}

/// Resolves `rel` against the scene directory and checks that it exists.
pub(crate) fn resolve(
    base_dir: Option<&Path>,
    rel: &str,
    file: &str,
    path: &str,
) -> Result<PathBuf, SceneError> {
    let p = Path::new(rel);
    let full = match base_dir {
        Some(d) if p.is_relative() => d.join(p),
        _ => p.to_path_buf(),
    };
    if full.is_file() {
        Ok(full)
    } else {
        Err(SceneError::MissingFile {
            file: file.to_string(),
            path: path.to_string(),
            target: full,
        })
    }
}

fn load_scaled_mesh(
    base_dir: Option<&Path>,
    rel: &str,
    scale: Vector3<f64>,
    file: &str,
    path: &str,
) -> Result<(PathBuf, TriangleMesh), SceneError> {
    let full = resolve(base_dir, rel, file, path)?;
    let mut mesh = load_mesh(&full).map_err(|source| SceneError::Mesh {
        file: file.to_string(),
        path: path.to_string(),
        source,
    })?;
    mesh.scale(scale);
    Ok((full, mesh))
}

impl Scene {
    /// Reads a `.toml`/`.json` scene file, loading meshes and clouds relative to it.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        let spec = SceneFile::load(path)?;
        Self::from_spec(spec, &path.display().to_string(), path.parent())
    }

    /// Parses TOML text; `file` labels errors and `base_dir` resolves relative file paths
    /// (`None`: relative to the working directory).
    pub fn from_toml_str(
        text: &str,
        file: &str,
        base_dir: Option<&Path>,
    ) -> Result<Self, SceneError> {
        Self::from_spec(SceneFile::from_toml_str(text, file)?, file, base_dir)
    }

    /// Parses JSON text; see [`Scene::from_toml_str`].
    pub fn from_json_str(
        text: &str,
        file: &str,
        base_dir: Option<&Path>,
    ) -> Result<Self, SceneError> {
        Self::from_spec(SceneFile::from_json_str(text, file)?, file, base_dir)
    }

    /// Builds the geometry of a scene file: validates it, loads meshes and the cloud, checks
    /// that obstacle meshes are closed and that the object does not lie inside an obstacle.
    pub fn from_spec(
        spec: SceneFile,
        file: &str,
        base_dir: Option<&Path>,
    ) -> Result<Self, SceneError> {
        spec.validate(file)?;
        let robots = spec
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let source = match (&r.model, &r.urdf) {
                    (_, Some(u)) => {
                        RobotSource::Urdf(resolve(base_dir, u, file, &format!("robots[{i}].urdf"))?)
                    }
                    (Some(m), None) => RobotSource::Model(m.clone()),
                    (None, None) => {
                        return Err(SceneError::Invalid {
                            file: file.to_string(),
                            path: format!("robots[{i}]"),
                            message: "needs a non-empty `model` or `urdf`".into(),
                        });
                    }
                };
                Ok(RobotPlacement {
                    name: r.name.clone(),
                    source,
                    base: r.base.to_isometry(),
                    urdf: super::urdf_placement::urdf_placement(r, i, file, base_dir)?,
                })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;

        let mut obstacles = Vec::with_capacity(spec.obstacles.len());
        for (i, o) in spec.obstacles.iter().enumerate() {
            let pose = o.pose.to_isometry();
            let path = format!("obstacles[{i}].shape");
            let geometry_error = |e: ObstacleError| SceneError::Invalid {
                file: file.to_string(),
                path: path.clone(),
                message: e.to_string(),
            };
            let obstacle = match &o.shape {
                ShapeSpec::Box { .. } => {
                    let h = o.shape.box_half_extents().unwrap_or_else(Vector3::zeros);
                    Obstacle::new_box(&o.name, h, pose).map_err(geometry_error)?
                }
                ShapeSpec::Plane { normal } => {
                    let n = normal.map_or(Vector3::z(), |n| Vector3::new(n[0], n[1], n[2]));
                    Obstacle::new_half_space(&o.name, n, pose).map_err(geometry_error)?
                }
                ShapeSpec::Cylinder { radius, height } => {
                    Obstacle::new_cylinder(&o.name, *radius, *height, pose)
                        .map_err(geometry_error)?
                }
                ShapeSpec::Sphere { radius } => {
                    Obstacle::new_sphere(&o.name, *radius, pose).map_err(geometry_error)?
                }
                ShapeSpec::Mesh { file: rel, scale } => {
                    let fpath = format!("{path}.file");
                    let s = scale.unwrap_or_default().to_vector();
                    let (full, mesh) = load_scaled_mesh(base_dir, rel, s, file, &fpath)?;
                    Obstacle::new_mesh(&o.name, &mesh, pose).map_err(|e| match e {
                        ObstacleError::NotWatertight(d) => SceneError::NotWatertight {
                            file: file.to_string(),
                            path: fpath.clone(),
                            mesh: full.clone(),
                            detail: d.to_string(),
                        },
                        other => geometry_error(other),
                    })?
                }
                // Rejected by `validate`; kept as an error rather than a panic.
                ShapeSpec::Procedural { .. } => {
                    return Err(SceneError::Invalid {
                        file: file.to_string(),
                        path: format!("{path}.type"),
                        message: "`procedural` shapes are for the object only".into(),
                    });
                }
            };
            obstacles.push(obstacle);
        }

        let geometry = match &spec.object.shape {
            ShapeSpec::Box { .. } => ObjectGeometry::Box {
                half_extents: spec
                    .object
                    .shape
                    .box_half_extents()
                    .unwrap_or_else(Vector3::zeros),
            },
            ShapeSpec::Cylinder { radius, height } => ObjectGeometry::Cylinder {
                radius: *radius,
                height: *height,
            },
            ShapeSpec::Sphere { radius } => ObjectGeometry::Sphere { radius: *radius },
            ShapeSpec::Mesh { file: rel, scale } => {
                let s = scale.unwrap_or_default().to_vector();
                let (path, mesh) = load_scaled_mesh(base_dir, rel, s, file, "object.shape.file")?;
                ObjectGeometry::Mesh { path, mesh }
            }
            ShapeSpec::Procedural { object } => {
                let mesh = object
                    .mesh()
                    .map_err(|e| super::file::procedural_error(file, "object.shape", e))?;
                ObjectGeometry::Procedural {
                    spec: object.clone(),
                    mesh,
                }
            }
            // Rejected by `validate`; kept as an error rather than a panic.
            ShapeSpec::Plane { .. } => {
                return Err(SceneError::Invalid {
                    file: file.to_string(),
                    path: "object.shape.type".into(),
                    message: "the object cannot be a plane".into(),
                });
            }
        };
        let object = SceneObject {
            name: spec.object.name.clone(),
            pose: spec.object.pose.to_isometry(),
            geometry,
        };
        check_object_clear(&object, &obstacles, file)?;

        let cloud = match &spec.point_cloud {
            None => None,
            Some(c) => {
                let full = resolve(base_dir, &c.file, file, "point_cloud.file")?;
                let raw = load_cloud(&full).map_err(|source| SceneError::Cloud {
                    file: file.to_string(),
                    path: "point_cloud.file".into(),
                    source,
                })?;
                let world = raw.transformed(&c.pose.to_isometry());
                let index = CloudIndex::new(&world);
                Some((world, index))
            }
        };

        Ok(Scene {
            spec,
            robots,
            obstacles,
            object,
            cloud,
        })
    }

    /// The scene file this scene was built from.
    pub fn spec(&self) -> &SceneFile {
        &self.spec
    }

    /// The robot placements (one or two).
    pub fn robots(&self) -> &[RobotPlacement] {
        &self.robots
    }

    /// The obstacles, in file order (indices match `Clearance::obstacle`).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Index of the obstacle with this name.
    pub fn obstacle_index(&self, name: &str) -> Option<usize> {
        self.obstacles.iter().position(|o| o.name() == name)
    }

    /// The object to grasp.
    pub fn object(&self) -> &SceneObject {
        &self.object
    }

    /// The observed point cloud in the world frame, if the scene has one.
    pub fn point_cloud(&self) -> Option<&PointCloud> {
        self.cloud.as_ref().map(|(c, _)| c)
    }

    /// The spatial index over the point cloud, built once at load time.
    pub fn cloud_index(&self) -> Option<&CloudIndex> {
        self.cloud.as_ref().map(|(_, i)| i)
    }

    /// Signed distance from `p` to every obstacle (negative inside).
    pub fn signed_distances(&self, p: &Point3<f64>) -> Vec<f64> {
        sdf::signed_distances(&self.obstacles, p)
    }

    /// Signed distances of a batch of points to every obstacle, row-major (point-major):
    /// entry `i * obstacles().len() + j` is point `i` against obstacle `j`.
    pub fn signed_distances_batch(&self, points: &[Point3<f64>]) -> Vec<f64> {
        sdf::signed_distances_batch(&self.obstacles, points)
    }

    /// Signed distance to the nearest obstacle and its index (`None` without obstacles).
    pub fn nearest_obstacle(&self, p: &Point3<f64>) -> Option<(f64, usize)> {
        sdf::nearest_obstacle(&self.obstacles, p)
    }

    /// [`Scene::nearest_obstacle`] for a batch of points.
    pub fn nearest_obstacle_batch(&self, points: &[Point3<f64>]) -> Vec<Option<(f64, usize)>> {
        sdf::nearest_obstacle_batch(&self.obstacles, points)
    }

    /// `min_{i, j} SDF_j(c_i) − ρ_i` over collision spheres and obstacles (paper Eq. 11).
    pub fn min_clearance(
        &self,
        centers: &[Point3<f64>],
        radii: &[f64],
    ) -> Result<Clearance, ClearanceError> {
        sdf::min_clearance(&self.obstacles, centers, radii)
    }

    /// `d_obj`: bottom-`k` mean of `‖c_i − p_j‖ − ρ_i` against the observed cloud (paper
    /// Eq. 12b); `None` if the scene has no point cloud.
    pub fn object_clearance(
        &self,
        centers: &[Point3<f64>],
        radii: &[f64],
        k: usize,
    ) -> Option<Result<f64, ClearanceError>> {
        self.cloud_index()
            .map(|i| i.bottom_k_mean(centers, radii, k))
    }
}

/// Rejects an object whose centre is inside an obstacle, or that penetrates one by more than
/// [`OBJECT_PENETRATION_TOLERANCE`].
fn check_object_clear(
    object: &SceneObject,
    obstacles: &[Obstacle],
    file: &str,
) -> Result<(), SceneError> {
    // A procedural object's origin lies on its resting face, i.e. exactly on the table top it
    // stands on, where round-off decides the sign of the distance; its bounding-box centre is
    // the point that must be outside every obstacle.
    let (centre, label) = match &object.geometry {
        ObjectGeometry::Procedural { mesh, .. } if !mesh.vertices.is_empty() => {
            let (lo, hi) = mesh
                .vertices
                .iter()
                .skip(1)
                .fold((mesh.vertices[0], mesh.vertices[0]), |(lo, hi), v| {
                    (lo.inf(v), hi.sup(v))
                });
            (
                object.pose * nalgebra::center(&lo, &hi),
                "bounding-box centre",
            )
        }
        _ => (Point3::from(object.pose.translation.vector), "origin"),
    };
    let pose = to_pose(&object.pose);
    let cylinder_pose = to_pose(
        &(object.pose
            * nalgebra::UnitQuaternion::from_axis_angle(
                &Vector3::x_axis(),
                std::f64::consts::FRAC_PI_2,
            )),
    );
    let trimesh;
    let (shape, shape_pose): (Box<dyn Shape>, _) = match &object.geometry {
        ObjectGeometry::Box { half_extents: h } => {
            (Box::new(Cuboid::new(to_dvec(&Point3::from(*h)))), pose)
        }
        ObjectGeometry::Cylinder { radius, height } => (
            Box::new(Cylinder::new(height / 2.0, *radius)),
            cylinder_pose,
        ),
        ObjectGeometry::Sphere { radius } => (Box::new(Ball::new(*radius)), pose),
        ObjectGeometry::Mesh { mesh, .. } | ObjectGeometry::Procedural { mesh, .. } => {
            trimesh = TriMesh::new(
                mesh.vertices.iter().map(to_dvec).collect(),
                mesh.triangles.clone(),
            )
            .ok();
            match trimesh {
                Some(t) => (Box::new(t), pose),
                None => return Ok(()), // an empty mesh was rejected by the loader already
            }
        }
    };
    // Mesh objects are checked by their vertices' signed distances: parry 0.31's composite
    // (triangle mesh) versus half-space contact reports depths of the order of the object's
    // height for a mesh resting on a floor far below it. For half-spaces and convex obstacles the
    // deepest point of a mesh is one of its vertices, so this test is exact there.
    let mesh_vertices: Option<Vec<Point3<f64>>> = object
        .geometry
        .mesh()
        .map(|m| m.vertices.iter().map(|v| object.pose * v).collect());
    for (index, o) in obstacles.iter().enumerate() {
        let inside = |detail: String| SceneError::ObjectInsideObstacle {
            file: file.to_string(),
            index,
            name: o.name().to_string(),
            detail,
        };
        let d = o.signed_distance(&centre);
        if d < 0.0 {
            return Err(inside(format!(
                "the object's {label} is {:.4} m inside it",
                -d
            )));
        }
        if let Some(vertices) = &mesh_vertices {
            let depth = vertices
                .iter()
                .map(|v| -o.signed_distance(v))
                .fold(f64::NEG_INFINITY, f64::max);
            if depth > OBJECT_PENETRATION_TOLERANCE {
                return Err(inside(format!("the object penetrates it by {depth:.4} m")));
            }
            continue;
        }
        let (oshape, opose) = o.parry_shape();
        // Pairs parry cannot handle (e.g. mesh vs mesh) fall back to the centre test above.
        // The obstacle goes first: parry 0.31.1's support-map-vs-half-space branch (object
        // first, plane second) does not invert the relative pose and reports bogus depths.
        if let Ok(Some(c)) =
            parry3d_f64::query::contact(opose, oshape, &shape_pose, shape.as_ref(), 0.0)
            && c.dist < -OBJECT_PENETRATION_TOLERANCE
        {
            return Err(inside(format!(
                "the object penetrates it by {:.4} m",
                -c.dist
            )));
        }
    }
    Ok(())
}
