//! The example scenes shipped in `grasp-plugin/scenes/`, embedded in the binary with
//! `include_str!` so that they load from any working directory.

use super::error::SceneError;
use super::model::Scene;

/// `(name, TOML text)` of every built-in scene.
const SCENES: &[(&str, &str)] = &[
    (
        "single_arm_shelf",
        include_str!("../../scenes/single_arm_shelf.toml"),
    ),
    (
        "dual_arm_box",
        include_str!("../../scenes/dual_arm_box.toml"),
    ),
];

/// Names of the built-in scenes.
pub fn names() -> Vec<&'static str> {
    SCENES.iter().map(|(n, _)| *n).collect()
}

/// The TOML source of a built-in scene, e.g. to write it out as a starting point.
pub fn source(name: &str) -> Option<&'static str> {
    SCENES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Loads a built-in scene by name (`"single_arm_shelf"` or `"dual_arm_box"`).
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
}
