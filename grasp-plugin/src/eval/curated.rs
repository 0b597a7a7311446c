//! The curated suite: the shipped scenes (`scene::builtin`) with the requested robot model at
//! every placement. The paper's curated set has four scenes per setting; the repository ships
//! one per setting so far (`single_arm_shelf`, `dual_arm_box`), and new built-in scenes join
//! the suite automatically by their robot count.

use super::case::EvalScene;
use super::error::EvalError;
use crate::data::pipeline::ArmKind;
use crate::object::DEFAULT_DENSITY;
use crate::scene::{Scene, SceneFile, builtin};

/// The curated scenes for `arm` with `robot` (a built-in model name) swapped in.
pub fn curated_scenes(arm: ArmKind, robot: &str) -> Result<Vec<EvalScene>, EvalError> {
    let arms = match arm {
        ArmKind::Single => 1,
        ArmKind::Dual => 2,
    };
    let mut out = Vec::new();
    for name in builtin::names() {
        let text = builtin::source(name).unwrap_or_default();
        let file = format!("builtin:{name}");
        let mut spec = SceneFile::from_toml_str(text, &file).map_err(|e| EvalError::Scene(e.to_string()))?;
        if spec.robots.len() != arms {
            continue;
        }
        for r in &mut spec.robots {
            r.model = Some(robot.to_owned());
            r.urdf = None;
        }
        let scene = Scene::from_spec(spec, &file, None).map_err(|e| EvalError::Scene(e.to_string()))?;
        out.push(EvalScene::from_primitive_scene(name, arm, scene, DEFAULT_DENSITY)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curated_scenes_take_the_requested_robot() {
        let s = curated_scenes(ArmKind::Dual, "panda").unwrap();
        assert_eq!(s.len(), 1);
        assert!(s[0].scene.robots().iter().all(|r| r.source == crate::scene::RobotSource::Model("panda".into())));
        assert_eq!(curated_scenes(ArmKind::Single, "ur5e").unwrap()[0].id, "single_arm_shelf");
    }
}
