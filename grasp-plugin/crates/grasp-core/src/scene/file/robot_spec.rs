//! A scene file's `[[robots]]` entry: a built-in `model`, or a user's `urdf` with the keys that
//! build it (`docs/scenes.md`, "Robots"; `docs/robots.md`, "Your own robot").

use serde::{Deserialize, Serialize};

use super::{PoseSpec, SceneError, Validator};

/// A robot placement. Exactly one of `model` (a built-in name such as `"panda"`) or `urdf`
/// (a path relative to the scene file) must be given; a `urdf` robot built from the scene also
/// needs `base_link` and `tip_link`, and may give the other keys below (they are refused for a
/// built-in `model`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Instance name, unique within the scene (e.g. `"left"`).
    pub name: String,
    /// Built-in robot model name, e.g. `"panda"` or `"ur5e"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// URDF file path relative to the scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The URDF chain's base link: its frame is the robot's base frame, placed by `base`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// The URDF chain's tip link (the flange): the gripper is mounted on its frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
    /// An SRDF file (relative to the scene file) whose `<disable_collisions>` link pairs are not
    /// self-collision checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub srdf: Option<String>,
    /// A collision-sphere file in this project's format (relative to the scene file); without
    /// it the spheres are derived from the URDF's collision meshes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spheres: Option<String>,
    /// A built-in gripper on the tip link: `"franka_hand"` or `"robotiq_2f85"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<String>,
    /// The gripper-base pose in the tip-link frame (default: the gripper's mount on its
    /// built-in arm, `Rz(π/4)` for the Franka Hand, identity for the Robotiq 2F-85).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper_mount: Option<PoseSpec>,
    /// Home joint values (radians or metres, chain order): the first IK seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<Vec<f64>>,
    /// Folders searched for `package://NAME/…` mesh paths, relative to the scene file, before
    /// the `ROS_PACKAGE_PATH` environment variable's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub package_path: Vec<String>,
    /// Pose of the robot base in the world frame.
    #[serde(default)]
    pub base: PoseSpec,
}

impl RobotSpec {
    /// The names of the URDF-only keys that are set.
    fn urdf_keys_set(&self) -> Vec<&'static str> {
        [
            ("base_link", self.base_link.is_some()),
            ("tip_link", self.tip_link.is_some()),
            ("srdf", self.srdf.is_some()),
            ("spheres", self.spheres.is_some()),
            ("gripper", self.gripper.is_some()),
            ("gripper_mount", self.gripper_mount.is_some()),
            ("home", self.home.is_some()),
            ("package_path", !self.package_path.is_empty()),
        ]
        .into_iter()
        .filter_map(|(k, set)| set.then_some(k))
        .collect()
    }

    /// Checks the source keys and the base pose; `path` is `robots[i]`.
    pub(super) fn validate(&self, v: &mut Validator, path: &str) -> Result<(), SceneError> {
        match (&self.model, &self.urdf) {
            (Some(m), None) if !m.trim().is_empty() => {
                if let Some(key) = self.urdf_keys_set().first() {
                    return Err(v.invalid(
                        &format!("{path}.{key}"),
                        format!(
                            "only for a `urdf` robot: the built-in model `{m}` has its own links, \
                             spheres, gripper and home"
                        ),
                    ));
                }
            }
            (None, Some(u)) if !u.trim().is_empty() => self.validate_urdf_keys(v, path)?,
            (Some(_), Some(_)) => {
                return Err(v.invalid(path, "give either `model` or `urdf`, not both".into()));
            }
            _ => return Err(v.invalid(path, "needs a non-empty `model` or `urdf`".into())),
        }
        self.base.validate(v, &format!("{path}.base"))
    }

    fn validate_urdf_keys(&self, v: &mut Validator, path: &str) -> Result<(), SceneError> {
        // `base_link` and `tip_link` are required to *build* the robot from the scene
        // (`reward::robot_for_placement` says so), not to load the scene: a program may place
        // its own `Robot` at a `urdf` placement.
        for (key, value) in [
            ("base_link", &self.base_link),
            ("tip_link", &self.tip_link),
            ("srdf", &self.srdf),
            ("spheres", &self.spheres),
            ("gripper", &self.gripper),
        ] {
            if value.as_ref().is_some_and(|s| s.trim().is_empty()) {
                return Err(v.invalid(&format!("{path}.{key}"), "must not be empty".into()));
            }
        }
        if let Some(mount) = &self.gripper_mount {
            if self.gripper.is_none() {
                return Err(v.invalid(
                    &format!("{path}.gripper_mount"),
                    "needs a `gripper` to mount".into(),
                ));
            }
            mount.validate(v, &format!("{path}.gripper_mount"))?;
        }
        if let Some(home) = &self.home {
            if home.is_empty() {
                return Err(v.invalid(&format!("{path}.home"), "must not be empty".into()));
            }
            v.finite_slice(&format!("{path}.home"), home)?;
        }
        for (k, dir) in self.package_path.iter().enumerate() {
            if dir.trim().is_empty() {
                return Err(v.invalid(
                    &format!("{path}.package_path[{k}]"),
                    "must not be empty".into(),
                ));
            }
        }
        Ok(())
    }
}
