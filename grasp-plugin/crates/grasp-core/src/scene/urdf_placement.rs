//! The URDF keys of a scene robot, compiled: file paths resolved against the scene's folder and
//! checked to exist. The robot module turns them into a robot (`reward::robot_for_placement`);
//! a scene knows nothing of robots.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;

use super::error::SceneError;
use super::file::RobotSpec;
use super::model::resolve;

/// What a `urdf` robot entry of a scene file says besides the URDF path
/// ([`super::RobotSource::Urdf`]), with every path resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfPlacement {
    /// The chain's base link (required to build the robot from the scene).
    pub base_link: Option<String>,
    /// The chain's tip link, the flange (required to build the robot from the scene).
    pub tip_link: Option<String>,
    /// The SRDF file, if given.
    pub srdf: Option<PathBuf>,
    /// The sphere file, if given (otherwise spheres are derived from the collision meshes).
    pub spheres: Option<PathBuf>,
    /// The built-in gripper's name, if given.
    pub gripper: Option<String>,
    /// The gripper-base pose in the tip-link frame, if given.
    pub gripper_mount: Option<Isometry3<f64>>,
    /// Home joint values, if given.
    pub home: Option<Vec<f64>>,
    /// The scene's `package_path` folders, resolved (searched before `ROS_PACKAGE_PATH`).
    pub package_path: Vec<PathBuf>,
    /// The scene file, for error messages.
    pub scene_file: String,
    /// The field path of the entry (`robots[0]`), for error messages.
    pub field: String,
}

/// Compiles the URDF keys of `spec` (entry `index` of `file`); `None` for a built-in model.
pub(crate) fn urdf_placement(
    spec: &RobotSpec,
    index: usize,
    file: &str,
    base_dir: Option<&Path>,
) -> Result<Option<UrdfPlacement>, SceneError> {
    if spec.urdf.is_none() {
        return Ok(None);
    }
    let field = format!("robots[{index}]");
    let file_key = |key: &str, value: &Option<String>| {
        value
            .as_ref()
            .map(|v| resolve(base_dir, v, file, &format!("{field}.{key}")))
            .transpose()
    };
    let mut package_path = Vec::new();
    for (k, dir) in spec.package_path.iter().enumerate() {
        let p = Path::new(dir);
        let full = match base_dir {
            Some(d) if p.is_relative() => d.join(p),
            _ => p.to_path_buf(),
        };
        if !full.is_dir() {
            return Err(SceneError::Invalid {
                file: file.to_string(),
                path: format!("{field}.package_path[{k}]"),
                message: format!("folder not found: {}", full.display()),
            });
        }
        package_path.push(full);
    }
    Ok(Some(UrdfPlacement {
        base_link: spec.base_link.clone(),
        tip_link: spec.tip_link.clone(),
        srdf: file_key("srdf", &spec.srdf)?,
        spheres: file_key("spheres", &spec.spheres)?,
        gripper: spec.gripper.clone(),
        gripper_mount: spec.gripper_mount.as_ref().map(|m| m.to_isometry()),
        home: spec.home.clone(),
        package_path,
        scene_file: file.to_string(),
        field,
    }))
}
