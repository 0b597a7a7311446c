//! Scenes: the scene file format, obstacles, signed distances, meshes and point clouds. A scene
//! is the setting of one evaluation in Sec. V-B (obstacles around an object, the arms' bases,
//! the curated scenes shipped in [`builtin`]), and it supplies the geometry of the clearance
//! rewards of Sec. IV-C: the signed distances of Eq. 11 and the cloud clearance of
//! Eqs. 12a–12b.
//!
//! May depend on [`crate::io`] (mesh and cloud files, re-exported here as `mesh_io` and
//! `cloud_io`) and [`crate::object`] (a scene's object); not on robots or rewards, which use
//! scenes and not the other way round.
//!
//! - [`file`](mod@file): the TOML/JSON schema ([`SceneFile`]) and its validation.
//! - [`model`]: the compiled [`Scene`] (robot placements, obstacles, object, cloud).
//! - [`obstacle`]: [`Obstacle`] shapes backed by parry, with world AABBs.
//! - [`sdf`]: signed distances and the sphere clearance of paper Eq. 11.
//! - [`cloud_index`]: k-d tree and the bottom-k cloud clearance of paper Eq. 12b.
//! - [`mesh_io`], [`cloud_io`]: STL/OBJ and PLY/NPY readers and writers.
//! - [`urdf_placement`]: the compiled URDF keys of a scene robot ([`UrdfPlacement`]).
//! - [`builtin`]: the example scenes, embedded.
//!
//! All geometry is `f64`; poses are `nalgebra::Isometry3<f64>`. See `docs/scenes.md`.

#![warn(missing_docs)]

pub mod builtin;
pub mod cloud_index;
pub mod error;
pub mod file;
pub use crate::io::{cloud as cloud_io, mesh as mesh_io};
pub mod model;
pub mod obstacle;
pub mod sdf;
pub mod urdf_placement;

pub use cloud_index::CloudIndex;
pub use cloud_io::{CloudError, PointCloud};
pub use error::SceneError;
pub use file::{
    ObjectSpec, ObstacleSpec, PointCloudSpec, PoseSpec, RobotSpec, Scale, SceneFile, ShapeSpec,
};
pub use mesh_io::{MeshError, TriangleMesh};
pub use model::{ObjectGeometry, RobotPlacement, RobotSource, Scene, SceneObject};
pub use obstacle::{Obstacle, ObstacleError, ObstacleGeometry};
pub use sdf::{Clearance, ClearanceError};
pub use urdf_placement::UrdfPlacement;
