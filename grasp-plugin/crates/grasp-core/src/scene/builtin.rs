//! The scenes shipped in `grasp-plugin/scenes/`, embedded in the binary with `include_str!` so
//! that they load from any working directory.
//!
//! The *curated* scenes are the eight of paper Sec. V-B (Fig. 4b), each on the Franka Panda and
//! on the UR5e ([`curated`], [`CURATED`]): single arm S1 Corridor, S2 Room Corner, S3 Shelf Top,
//! S4 Partition Board; dual arm S1 Table, S2 Wall, S3 Box, S4 Shelf. Two older names are kept as
//! aliases: `single_arm_shelf` is `single_shelf_top` and `dual_arm_box` is `dual_box`.

use super::error::SceneError;
use super::model::Scene;

/// `(name, TOML text)` of every built-in scene file.
const SCENES: &[(&str, &str)] = &[
    (
        "single_corridor",
        include_str!("../../../../scenes/single_corridor.toml"),
    ),
    (
        "single_room_corner",
        include_str!("../../../../scenes/single_room_corner.toml"),
    ),
    (
        "single_shelf_top",
        include_str!("../../../../scenes/single_shelf_top.toml"),
    ),
    (
        "single_partition",
        include_str!("../../../../scenes/single_partition.toml"),
    ),
    (
        "dual_table",
        include_str!("../../../../scenes/dual_table.toml"),
    ),
    (
        "dual_wall",
        include_str!("../../../../scenes/dual_wall.toml"),
    ),
    ("dual_box", include_str!("../../../../scenes/dual_box.toml")),
    (
        "dual_shelf",
        include_str!("../../../../scenes/dual_shelf.toml"),
    ),
    (
        "single_corridor_ur5e",
        include_str!("../../../../scenes/single_corridor_ur5e.toml"),
    ),
    (
        "single_room_corner_ur5e",
        include_str!("../../../../scenes/single_room_corner_ur5e.toml"),
    ),
    (
        "single_shelf_top_ur5e",
        include_str!("../../../../scenes/single_shelf_top_ur5e.toml"),
    ),
    (
        "single_partition_ur5e",
        include_str!("../../../../scenes/single_partition_ur5e.toml"),
    ),
    (
        "dual_table_ur5e",
        include_str!("../../../../scenes/dual_table_ur5e.toml"),
    ),
    (
        "dual_wall_ur5e",
        include_str!("../../../../scenes/dual_wall_ur5e.toml"),
    ),
    (
        "dual_box_ur5e",
        include_str!("../../../../scenes/dual_box_ur5e.toml"),
    ),
    (
        "dual_shelf_ur5e",
        include_str!("../../../../scenes/dual_shelf_ur5e.toml"),
    ),
];

/// `(alias, scene)`: older names that examples and the README use. An alias loads exactly the
/// scene it points to (including that scene's `name` field).
const ALIASES: &[(&str, &str)] = &[
    ("single_arm_shelf", "single_shelf_top"),
    ("dual_arm_box", "dual_box"),
];

/// Whether a curated scene is for one arm or two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arms {
    /// One arm (single-arm prior, [`crate::reward::SingleArmEvaluator`]).
    Single,
    /// Two arms (dual-arm prior, [`crate::reward::DualArmEvaluator`]).
    Dual,
}

/// A curated scene of paper Sec. V-B.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CuratedScene {
    /// Built-in name, for [`load`].
    pub name: &'static str,
    /// One or two arms.
    pub arms: Arms,
    /// Built-in robot model of every arm in the scene (`"panda"` or `"ur5e"`).
    pub robot: &'static str,
    /// Paper label within its arm setting, `"S1"` to `"S4"`.
    pub label: &'static str,
    /// Paper title, e.g. `"Room Corner"`.
    pub title: &'static str,
}

impl CuratedScene {
    /// Loads the scene.
    pub fn load(&self) -> Result<Scene, SceneError> {
        load(self.name)
    }
}

const fn cs(
    name: &'static str,
    arms: Arms,
    robot: &'static str,
    label: &'static str,
    title: &'static str,
) -> CuratedScene {
    CuratedScene {
        name,
        arms,
        robot,
        label,
        title,
    }
}

/// Every curated scene: single-arm Panda, dual-arm Panda, single-arm UR5e, dual-arm UR5e, each
/// in paper order S1-S4.
pub const CURATED: &[CuratedScene] = &[
    cs("single_corridor", Arms::Single, "panda", "S1", "Corridor"),
    cs(
        "single_room_corner",
        Arms::Single,
        "panda",
        "S2",
        "Room Corner",
    ),
    cs("single_shelf_top", Arms::Single, "panda", "S3", "Shelf Top"),
    cs(
        "single_partition",
        Arms::Single,
        "panda",
        "S4",
        "Partition Board",
    ),
    cs("dual_table", Arms::Dual, "panda", "S1", "Table"),
    cs("dual_wall", Arms::Dual, "panda", "S2", "Wall"),
    cs("dual_box", Arms::Dual, "panda", "S3", "Box"),
    cs("dual_shelf", Arms::Dual, "panda", "S4", "Shelf"),
    cs(
        "single_corridor_ur5e",
        Arms::Single,
        "ur5e",
        "S1",
        "Corridor",
    ),
    cs(
        "single_room_corner_ur5e",
        Arms::Single,
        "ur5e",
        "S2",
        "Room Corner",
    ),
    cs(
        "single_shelf_top_ur5e",
        Arms::Single,
        "ur5e",
        "S3",
        "Shelf Top",
    ),
    cs(
        "single_partition_ur5e",
        Arms::Single,
        "ur5e",
        "S4",
        "Partition Board",
    ),
    cs("dual_table_ur5e", Arms::Dual, "ur5e", "S1", "Table"),
    cs("dual_wall_ur5e", Arms::Dual, "ur5e", "S2", "Wall"),
    cs("dual_box_ur5e", Arms::Dual, "ur5e", "S3", "Box"),
    cs("dual_shelf_ur5e", Arms::Dual, "ur5e", "S4", "Shelf"),
];

/// The curated scenes for an arm setting and a robot model (`"panda"` or `"ur5e"`), in paper
/// order S1-S4; empty for an unknown robot.
pub fn curated(arms: Arms, robot: &str) -> Vec<&'static CuratedScene> {
    CURATED
        .iter()
        .filter(|c| c.arms == arms && c.robot == robot)
        .collect()
}

/// Names of the built-in scenes: every scene file, then the aliases.
pub fn names() -> Vec<&'static str> {
    SCENES
        .iter()
        .map(|(n, _)| *n)
        .chain(ALIASES.iter().map(|(a, _)| *a))
        .collect()
}

/// The scene an alias points to (`None` if `name` is not an alias).
pub fn alias_target(name: &str) -> Option<&'static str> {
    ALIASES.iter().find(|(a, _)| *a == name).map(|(_, t)| *t)
}

/// The TOML source of a built-in scene or alias, e.g. to write it out as a starting point.
pub fn source(name: &str) -> Option<&'static str> {
    let name = alias_target(name).unwrap_or(name);
    SCENES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Loads a built-in scene by name (see [`names`]), e.g. `"single_corridor"` or `"dual_arm_box"`.
///
/// Built-in scenes use primitives and procedural objects only, so they reference no files.
pub fn load(name: &str) -> Result<Scene, SceneError> {
    let text = source(name).ok_or_else(|| SceneError::UnknownBuiltin {
        name: name.to_string(),
        known: names().join(", "),
    })?;
    Scene::from_toml_str(text, &format!("builtin:{name}"), None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectGeometry, RobotSource};

    #[test]
    fn every_builtin_loads() {
        for n in names() {
            let s = load(n).unwrap_or_else(|e| panic!("{n}: {e}"));
            assert!(!s.obstacles().is_empty());
        }
        assert!(matches!(
            load("nope"),
            Err(SceneError::UnknownBuiltin { .. })
        ));
    }

    #[test]
    fn curated_scenes_match_their_listing() {
        assert_eq!(CURATED.len(), 16);
        for c in CURATED {
            let s = c.load().unwrap_or_else(|e| panic!("{}: {e}", c.name));
            let want = if c.arms == Arms::Single { 1 } else { 2 };
            assert_eq!(s.robots().len(), want, "{}", c.name);
            for r in s.robots() {
                assert_eq!(r.source, RobotSource::Model(c.robot.into()), "{}", c.name);
            }
            assert_eq!(s.spec().name.as_deref(), Some(c.name));
            assert!(
                matches!(s.object().geometry, ObjectGeometry::Procedural { .. }),
                "{}: curated objects are procedural",
                c.name
            );
        }
        for arms in [Arms::Single, Arms::Dual] {
            for robot in ["panda", "ur5e"] {
                let l: Vec<_> = curated(arms, robot).iter().map(|c| c.label).collect();
                assert_eq!(l, ["S1", "S2", "S3", "S4"], "{arms:?} {robot}");
            }
        }
        assert!(curated(Arms::Single, "kuka").is_empty());
        assert_eq!(source("single_arm_shelf"), source("single_shelf_top"));
        assert_eq!(source("dual_arm_box"), source("dual_box"));
        assert_eq!(alias_target("dual_box"), None);
    }
}
