//! The shipped scene files evaluate to rewards with full breakdowns.

use std::path::PathBuf;

use grasp_core::reward::{
    ArmPlacement, DualArmEvaluator, DualPlacement, EvaluatorOptions, RewardConfig,
    SingleArmEvaluator,
};
use grasp_core::scene::Scene;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The scenes these tests were written against, kept as fixtures when the built-in names
/// became aliases of the curated scenes.
fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/it/scenes")
        .join(format!("legacy_{name}.toml"))
}

fn scene_file(name: &str) -> Scene {
    Scene::load(&scene_path(name)).unwrap()
}

fn pose(at: Point3<f64>, z: Vector3<f64>, x: Vector3<f64>) -> Isometry3<f64> {
    let z = z.normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
    Isometry3::from_parts(
        Translation3::from(at.coords),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

#[test]
fn single_arm_shelf_file() {
    let scene = scene_file("single_arm_shelf");
    let ev =
        SingleArmEvaluator::from_scene(&scene, ArmPlacement::Only, &EvaluatorOptions::default())
            .unwrap();
    // No cloud in the file: 2,048 samples of the can's surface stand in for it.
    assert!(scene.point_cloud().is_none());
    assert_eq!(ev.cloud_len(), 2048);
    let can = Point3::new(0.72, 0.05, 0.77);
    // Front grasp (approach +X, closing along Y) and a top grasp (approach −Z), which has to
    // bring the wrist into the 0.41 m gap under the top board.
    let front = pose(can - Vector3::x() * 0.09, Vector3::x(), Vector3::y());
    let top = pose(can + Vector3::z() * 0.15, -Vector3::z(), Vector3::y());
    let e = ev.evaluate(&[front, top]);
    for g in &e {
        println!("{}", serde_json::to_string(g).unwrap());
        let m = g.measures.as_ref().unwrap();
        assert!(g.reward.is_finite() && g.reward.abs() <= ev.bound());
        assert!(
            m.d_env.is_some()
                && scene
                    .obstacle_index(m.env_obstacle.as_deref().unwrap())
                    .is_some()
        );
        assert_eq!(g.q.len(), 7);
    }
    assert!(e[0].verdicts.reachable, "{:?}", e[0]);
    let text = std::fs::read_to_string(scene_path("single_arm_shelf")).unwrap();
    let same = SingleArmEvaluator::from_scene(
        &Scene::from_toml_str(&text, "in-memory", None).unwrap(),
        ArmPlacement::Only,
        &EvaluatorOptions::default(),
    )
    .unwrap();
    assert_eq!(
        same.evaluate(&[front, top]),
        e,
        "file and in-memory copy must agree"
    );
}

#[test]
fn dual_arm_box_file_with_a_config_file() {
    let scene = scene_file("dual_arm_box");
    let config = RewardConfig::from_toml_str("[weights]\ninter = 2.0\n").unwrap();
    let opts = EvaluatorOptions {
        reward: config,
        ..Default::default()
    };
    let ev = DualArmEvaluator::from_scene(&scene, DualPlacement::Scene, &opts).unwrap();
    assert_eq!(ev.robot(0).name(), "ur5e");
    let tote = Isometry3::from_parts(
        Translation3::new(0.6, 0.0, 0.475),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2),
    );
    let long = tote.rotation * Vector3::x();
    let at = |y: f64| tote * Point3::new(0.0, y, 0.0) + Vector3::new(0.0, 0.0, 0.195);
    let pair = [
        pose(at(0.08), -Vector3::z(), long),
        pose(at(-0.08), -Vector3::z(), long),
    ];
    let e = ev.evaluate_one(&pair);
    println!("{}", serde_json::to_string(&e).unwrap());
    assert!(!e.non_finite && e.reward.is_finite() && e.reward.abs() <= ev.bound());
    assert!((e.reward - (2.0 * e.r_inter + e.arms[0].reward.min(e.arms[1].reward))).abs() < 1e-12);
    for g in &e.arms {
        assert!(g.verdicts.reachable && g.measures.is_some() && g.q.len() == 6);
    }
}
