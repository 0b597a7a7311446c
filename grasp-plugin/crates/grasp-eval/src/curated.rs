//! The curated suite of paper Sec. V-B: four scenes per arm setting and robot
//! (`scene::builtin::curated`, S1–S4 in paper order), each for the Panda and the UR5e.

use super::case::EvalScene;
use super::error::EvalError;
use grasp_core::object::DEFAULT_DENSITY;
use grasp_core::scene::builtin::{self, Arms};
use grasp_train::data::pipeline::ArmKind;

/// The curated scenes for `arm` and `robot` (`"panda"` or `"ur5e"`), in paper order; the id is
/// the built-in scene name.
pub fn curated_scenes(arm: ArmKind, robot: &str) -> Result<Vec<EvalScene>, EvalError> {
    let arms = match arm {
        ArmKind::Single => Arms::Single,
        ArmKind::Dual => Arms::Dual,
    };
    let list = builtin::curated(arms, robot);
    if list.is_empty() {
        return Err(EvalError::Input(format!(
            "--robot `{robot}`: no curated scenes (known robots: panda, ur5e)"
        )));
    }
    list.iter()
        .map(|c| {
            let scene = c.load().map_err(|e| EvalError::Scene(e.to_string()))?;
            EvalScene::from_scene(c.name, arm, scene, DEFAULT_DENSITY)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_curated_scenes_per_setting_with_the_requested_robot() {
        for arm in [ArmKind::Single, ArmKind::Dual] {
            let s = curated_scenes(arm, "ur5e").unwrap();
            assert_eq!(s.len(), 4);
            for c in &s {
                assert!(
                    c.scene
                        .robots()
                        .iter()
                        .all(|r| r.source == grasp_core::scene::RobotSource::Model("ur5e".into())),
                    "{}",
                    c.id
                );
            }
        }
        assert!(
            curated_scenes(ArmKind::Single, "kuka")
                .unwrap_err()
                .to_string()
                .contains("kuka")
        );
    }
}
