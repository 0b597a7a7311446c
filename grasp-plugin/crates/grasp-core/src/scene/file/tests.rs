//! Unit tests of the parent module.

use super::*;

const MINIMAL: &str = r#"
[[robots]]
name = "arm"
model = "panda"

[object]
shape = { type = "sphere", radius = 0.03 }
pose = { xyz = [0.5, 0, 0.1] }
"#;

#[test]
fn minimal_scene_parses() {
    let s = SceneFile::from_toml_str(MINIMAL, "m.toml").unwrap();
    assert_eq!(s.robots[0].model.as_deref(), Some("panda"));
    assert_eq!(s.object.shape, ShapeSpec::Sphere { radius: 0.03 });
}

#[test]
fn unknown_key_inside_tagged_shape_is_rejected() {
    let text = MINIMAL.replace("radius = 0.03", "radius = 0.03, colour = 1");
    let e = SceneFile::from_toml_str(&text, "m.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("m.toml: object.shape: ") && e.contains("colour"),
        "{e}"
    );
}

#[test]
fn absurd_sizes_and_positions_are_refused_with_the_field_and_the_limit() {
    const TABLE: &str = r#"
[[obstacles]]
name = "table"
pose = { xyz = [0.5, 0, 0.3] }
shape = { type = "box", size = [0.8, 0.6, 0.04] }
"#;
    let scene = format!("{MINIMAL}{TABLE}");
    SceneFile::from_toml_str(&scene, "m.toml").unwrap();
    let cases = [
        (
            "{ type = \"sphere\", radius = 0.03 }",
            "{ type = \"cylinder\", radius = 1e6, height = 0.1 }",
            "object.shape.radius: must be between 0.0001 and 100 m",
            "1e6",
        ),
        (
            "{ type = \"sphere\", radius = 0.03 }",
            "{ type = \"box\", size = [1e-9, 0.05, 0.05] }",
            "object.shape.size[0]: must be between 0.0001 and 100 m",
            "1e-9",
        ),
        (
            "{ type = \"sphere\", radius = 0.03 }",
            "{ type = \"box\", half_extents = [0.02, 60.0, 0.02] }",
            "object.shape.half_extents[1]: must be between 0.00005 and 50 m",
            "60",
        ),
        (
            "size = [0.8, 0.6, 0.04]",
            "size = [1e300, 0.6, 0.04]",
            "obstacles[0].shape.size[0]: must be between 0.0001 and 100 m",
            "1e300",
        ),
        (
            "pose = { xyz = [0.5, 0, 0.1] }",
            "pose = { xyz = [1e300, 0, 0.1] }",
            "object.pose.xyz[0]: must be within 1000 m of the world origin",
            "1e300",
        ),
        (
            "pose = { xyz = [0.5, 0, 0.3] }",
            "pose = { xyz = [0.5, 0, -2000.0] }",
            "obstacles[0].pose.xyz[2]: must be within 1000 m",
            "-2000",
        ),
        (
            "model = \"panda\"",
            "model = \"panda\"\nbase = { xyz = [0, 5e3, 0] }",
            "robots[0].base.xyz[1]: must be within 1000 m",
            "5000",
        ),
    ];
    for (from, to, message, value) in cases {
        let text = scene.replacen(from, to, 1);
        assert_ne!(text, scene, "{to}");
        let e = SceneFile::from_toml_str(&text, "m.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.toml: ") && e.contains(message) && e.contains(value),
            "{e}"
        );
    }
}

#[test]
fn rpy_follows_ros_convention() {
    let (r, p, y) = (0.3, -0.7, 1.9);
    let pose = PoseSpec {
        xyz: [0.0; 3],
        rpy: Some([r, p, y]),
        quat_xyzw: None,
    }
    .to_isometry();
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y);
    let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p);
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
    assert!(pose.rotation.angle_to(&(rz * ry * rx)) < 1e-12);
}

#[test]
fn quaternion_is_xyzw_and_normalized() {
    // 90 degrees about Z, scaled by 2.
    let h = std::f64::consts::FRAC_1_SQRT_2 * 2.0;
    let pose = PoseSpec {
        xyz: [0.0; 3],
        rpy: None,
        quat_xyzw: Some([0.0, 0.0, h, h]),
    }
    .to_isometry();
    let v = pose * nalgebra::Point3::new(1.0, 0.0, 0.0);
    assert!((v - nalgebra::Point3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
}
