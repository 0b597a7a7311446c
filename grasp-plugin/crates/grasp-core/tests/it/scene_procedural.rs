//! Procedural objects (`shape = { type = "procedural", object = { kind = ... } }`) in scene files.

use grasp_core::object::{Object, ObjectSpec};
use grasp_core::reward::{EvaluatorOptions, resolve_cloud};
use grasp_core::scene::{ObjectGeometry, Scene, SceneError, SceneFile};

/// A Panda in front of a table (top at z = 0.4) with a mug standing on it.
const MUG_ON_TABLE: &str = r#"
[[robots]]
name = "arm"
model = "panda"

[[obstacles]]
name = "table"
pose = { xyz = [0.6, 0.0, 0.375] }
shape = { type = "box", size = [0.8, 0.6, 0.05] }

[object]
name = "mug"
pose = { xyz = [0.55, 0.05, 0.4], rpy = [0.0, 0.0, 0.7] }
shape = { type = "procedural", object = { kind = "mug", radius = 0.04, height = 0.1, wall_thickness = 0.005, bottom_thickness = 0.006, handle_height = 0.07, handle_reach = 0.03, handle_width = 0.01, handle_thickness = 0.01 } }
"#;

fn mug_spec(scene: &Scene) -> ObjectSpec {
    match &scene.object().geometry {
        ObjectGeometry::Procedural { spec, .. } => spec.clone(),
        g => panic!("expected a procedural object, got {g:?}"),
    }
}

#[test]
fn procedural_mug_loads_as_a_mesh_in_the_library_frame() {
    let scene = Scene::from_toml_str(MUG_ON_TABLE, "mug.toml", None).unwrap();
    let spec = mug_spec(&scene);
    assert_eq!(spec.kind(), "mug");
    let mesh = scene
        .object()
        .geometry
        .mesh()
        .expect("procedural objects carry a mesh");
    assert_eq!(mesh, &spec.mesh().unwrap());
    // The resting face is local z = 0, so the mug's lowest point is the table top.
    let lowest = mesh
        .vertices
        .iter()
        .map(|v| (scene.object().pose * v).z)
        .fold(f64::INFINITY, f64::min);
    assert!((lowest - 0.4).abs() < 1e-12, "lowest point {lowest}");
    // Round trips keep the nested spec.
    let f = SceneFile::from_toml_str(MUG_ON_TABLE, "mug.toml").unwrap();
    let back = SceneFile::from_json_str(&f.to_json_string().unwrap(), "rt.json").unwrap();
    assert_eq!(back, f);
    let back = SceneFile::from_toml_str(&f.to_toml_string().unwrap(), "rt.toml").unwrap();
    assert_eq!(back, f);
}

#[test]
fn sampled_object_cloud_lies_on_the_mug_surface() {
    let scene = Scene::from_toml_str(MUG_ON_TABLE, "mug.toml", None).unwrap();
    let cloud = resolve_cloud(&scene, &EvaluatorOptions::default()).unwrap();
    assert!(cloud.len() >= 1000);
    let solid =
        grasp_core::grasp::antipodal::SolidObject::new(&mug_spec(&scene).mesh().unwrap()).unwrap();
    let inv = scene.object().pose.inverse();
    let mut handle_side = 0;
    for p in cloud.points() {
        let local = inv * p;
        let d = solid.surface_distance(&local);
        assert!(d.abs() < 1e-9, "{local:?} is {d} m from the mug surface");
        if local.x > 0.045 {
            handle_side += 1;
        }
    }
    // Some samples land on the handle (beyond the cup's radius), so the frame is the mug's.
    assert!(handle_side > 0);
    // Mass properties from the same spec: the cup is hollow, so its volume is far below the
    // solid cylinder's.
    let o = Object::from_spec(&mug_spec(&scene), 500.0).unwrap();
    assert!(o.volume() < 0.5 * std::f64::consts::PI * 0.04f64.powi(2) * 0.1);
}

#[test]
fn procedural_obstacle_is_refused_with_its_path() {
    let text = MUG_ON_TABLE.replace(
        r#"shape = { type = "box", size = [0.8, 0.6, 0.05] }"#,
        r#"shape = { type = "procedural", object = { kind = "box", size = [0.8, 0.6, 0.05] } }"#,
    );
    let e = Scene::from_toml_str(&text, "scenes/x.toml", None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SceneError::Invalid { .. }), "{msg}");
    assert!(
        msg.starts_with("scenes/x.toml: obstacles[0].shape.type: ") && msg.contains("object only"),
        "{msg}"
    );
}

#[test]
fn bad_procedural_parameters_name_the_nested_field() {
    let text = MUG_ON_TABLE.replace("wall_thickness = 0.005", "wall_thickness = 0.05");
    let msg = Scene::from_toml_str(&text, "scenes/x.toml", None)
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("scenes/x.toml: object.shape.object.wall_thickness: "),
        "{msg}"
    );
    let text = MUG_ON_TABLE.replace("kind = \"mug\"", "kind = \"teapot\"");
    let msg = Scene::from_toml_str(&text, "scenes/x.toml", None)
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("scenes/x.toml: object.shape: ") && msg.contains("teapot"),
        "{msg}"
    );
    // A mug sunk 2 cm into the table is caught by the penetration check.
    let text = MUG_ON_TABLE.replace("xyz = [0.55, 0.05, 0.4]", "xyz = [0.55, 0.05, 0.38]");
    let msg = Scene::from_toml_str(&text, "scenes/x.toml", None)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("obstacles[0] (`table`)"), "{msg}");
}
