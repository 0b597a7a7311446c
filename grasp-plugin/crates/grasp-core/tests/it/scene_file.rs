//! Scene files: TOML/JSON round trips and every bad-input case, with the field named.

use std::path::{Path, PathBuf};

use grasp_core::io::cloud::{self, PlyEncoding};
use grasp_core::io::mesh::{self, box_mesh};
use grasp_core::scene::{PointCloud, RobotSource, Scene, SceneError, SceneFile, builtin};
use nalgebra::{Point3, Vector3};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("s2g-scene-file-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BASE: &str = r#"
name = "t"

[[robots]]
name = "arm"
model = "panda"
base = { xyz = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.5] }

[[obstacles]]
name = "floor"
shape = { type = "plane" }
pose = { xyz = [0.0, 0.0, -0.01] }

[[obstacles]]
name = "table"
pose = { xyz = [0.6, 0.0, 0.375] }
shape = { type = "box", size = [0.8, 0.6, 0.05] }

[[obstacles]]
name = "wall"
pose = { xyz = [1.2, 0.0, 0.5] }
shape = { type = "box", size = [0.02, 1.0, 1.0] }

[object]
pose = { xyz = [0.6, 0.0, 0.45] }
shape = { type = "box", half_extents = [0.05, 0.05, 0.05] }
"#;

fn toml_err(text: &str) -> String {
    let e = SceneFile::from_toml_str(text, "scenes/x.toml")
        .and_then(|s| {
            Scene::from_spec(s, "scenes/x.toml", None)
                .map(|_| ())
                .map(|_| unreachable_ok())
        })
        .unwrap_err();
    e.to_string()
}

/// Marker so that `toml_err` fails loudly if a bad input is accepted.
fn unreachable_ok() -> SceneFile {
    panic!("bad input was accepted")
}

#[test]
fn base_scene_is_valid() {
    let s = Scene::from_toml_str(BASE, "x.toml", None).unwrap();
    assert_eq!(s.obstacles().len(), 3);
    assert_eq!(s.robots()[0].source, RobotSource::Model("panda".into()));
}

#[test]
fn toml_and_json_round_trip_for_builtins_and_base() {
    let mut files: Vec<SceneFile> = builtin::names()
        .into_iter()
        .map(|n| SceneFile::from_toml_str(builtin::source(n).unwrap(), n).unwrap())
        .collect();
    files.push(SceneFile::from_toml_str(BASE, "base").unwrap());
    for f in files {
        let toml_text = f.to_toml_string().unwrap();
        let back = SceneFile::from_toml_str(&toml_text, "rt.toml").unwrap();
        assert_eq!(back, f, "TOML round trip:\n{toml_text}");
        let json_text = f.to_json_string().unwrap();
        let back = SceneFile::from_json_str(&json_text, "rt.json").unwrap();
        assert_eq!(back, f, "JSON round trip:\n{json_text}");
    }
}

#[test]
fn files_on_disk_load_by_extension() {
    let dir = tmpdir("ext");
    let spec = SceneFile::from_toml_str(BASE, "base").unwrap();
    std::fs::write(dir.join("a.json"), spec.to_json_string().unwrap()).unwrap();
    std::fs::write(dir.join("a.toml"), BASE).unwrap();
    let a = Scene::load(&dir.join("a.json")).unwrap();
    let b = Scene::load(&dir.join("a.toml")).unwrap();
    assert_eq!(a.spec(), b.spec());
    assert!(matches!(
        Scene::load(&dir.join("a.yaml")),
        Err(SceneError::UnsupportedFormat { .. })
    ));
    assert!(matches!(
        Scene::load(&dir.join("missing.toml")),
        Err(SceneError::Io { .. })
    ));
}

#[test]
fn unknown_keys_are_rejected_with_their_section() {
    let e = toml_err(&format!("colour = 3\n{BASE}"));
    assert!(
        e.starts_with("scenes/x.toml: ") && e.contains("unknown field `colour`"),
        "{e}"
    );
    let e = toml_err(&BASE.replace("name = \"wall\"", "name = \"wall\"\nmaterial = \"wood\""));
    assert!(
        e.starts_with("scenes/x.toml: obstacles[2]: ") && e.contains("material"),
        "{e}"
    );
    let e = toml_err(&BASE.replace(
        "size = [0.8, 0.6, 0.05]",
        "size = [0.8, 0.6, 0.05], mass = 3",
    ));
    assert!(
        e.starts_with("scenes/x.toml: obstacles[1].shape: ") && e.contains("mass"),
        "{e}"
    );
    let e = toml_err(&BASE.replace("rpy = [0.0, 0.0, 0.5]", "ypr = [0.0, 0.0, 0.5]"));
    assert!(
        e.starts_with("scenes/x.toml: robots[0].base: ") && e.contains("ypr"),
        "{e}"
    );
    let e = toml_err(&BASE.replace("type = \"box\", half", "type = \"cube\", half"));
    assert!(
        e.starts_with("scenes/x.toml: object.shape: ") && e.contains("cube"),
        "{e}"
    );
    // JSON too.
    let spec = SceneFile::from_toml_str(BASE, "b").unwrap();
    let json = spec.to_json_string().unwrap().replacen(
        "\"name\": \"floor\"",
        "\"name\": \"floor\", \"oops\": 1",
        1,
    );
    let e = SceneFile::from_json_str(&json, "x.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("x.json: obstacles[0]: ") && e.contains("oops"),
        "{e}"
    );
}

#[test]
fn non_positive_sizes_name_the_exact_field() {
    let e = toml_err(&BASE.replace("size = [0.02, 1.0, 1.0]", "size = [0.02, -0.1, 1.0]"));
    assert_eq!(
        e,
        "scenes/x.toml: obstacles[2].shape.size[1]: must be positive, got -0.1"
    );
    let e = toml_err(&BASE.replace(
        "half_extents = [0.05, 0.05, 0.05]",
        "half_extents = [0.05, 0.05, 0.0]",
    ));
    assert_eq!(
        e,
        "scenes/x.toml: object.shape.half_extents[2]: must be positive, got 0"
    );
    let text = format!(
        "{BASE}\n[[obstacles]]\nname = \"post\"\nshape = {{ type = \"cylinder\", radius = 0.1, height = -2 }}\n"
    );
    // (The appended obstacle follows [object] in the text, which TOML allows.)
    let e = toml_err(&text);
    assert_eq!(
        e,
        "scenes/x.toml: obstacles[3].shape.height: must be positive, got -2"
    );
    let text = format!(
        "{BASE}\n[[obstacles]]\nname = \"ball\"\nshape = {{ type = \"sphere\", radius = 0 }}\n"
    );
    assert_eq!(
        toml_err(&text),
        "scenes/x.toml: obstacles[3].shape.radius: must be positive, got 0"
    );
    let text = format!(
        "{BASE}\n[[obstacles]]\nname = \"m\"\nshape = {{ type = \"mesh\", file = \"a.obj\", scale = [1, 0, 1] }}\n"
    );
    assert_eq!(
        toml_err(&text),
        "scenes/x.toml: obstacles[3].shape.scale[1]: must be positive, got 0"
    );
}

#[test]
fn nan_and_infinity_are_rejected_anywhere() {
    let e = toml_err(&BASE.replace("rpy = [0.0, 0.0, 0.5]", "rpy = [0.0, nan, 0.5]"));
    assert_eq!(
        e,
        "scenes/x.toml: robots[0].base.rpy[1]: must be finite, got NaN"
    );
    let e = toml_err(&BASE.replace("xyz = [0.6, 0.0, 0.375]", "xyz = [0.6, inf, 0.375]"));
    assert_eq!(
        e,
        "scenes/x.toml: obstacles[1].pose.xyz[1]: must be finite, got inf"
    );
    let e = toml_err(&BASE.replace("size = [0.8, 0.6, 0.05]", "size = [0.8, -inf, 0.05]"));
    assert_eq!(
        e,
        "scenes/x.toml: obstacles[1].shape.size[1]: must be finite, got -inf"
    );
    let e = toml_err(
        &BASE
            .replace("xyz = [0.6, 0.0, 0.45]", "xyz = [0.6, 0.0, 0.45]\n\n# x\n")
            .replace(
                "pose = { xyz = [0.0, 0.0, -0.01] }",
                "pose = { xyz = [0.0, 0.0, -0.01], quat_xyzw = [0.0, 0.0, nan, 1.0] }",
            ),
    );
    assert_eq!(
        e,
        "scenes/x.toml: obstacles[0].pose.quat_xyzw[2]: must be finite, got NaN"
    );
    // JSON has no NaN literal; an overflowing number is a syntax error, not an infinity.
    let spec = SceneFile::from_toml_str(BASE, "b").unwrap();
    let json = spec.to_json_string().unwrap().replacen("0.375", "1e999", 1);
    assert!(matches!(
        SceneFile::from_json_str(&json, "x.json"),
        Err(SceneError::Syntax { .. })
    ));
}

#[test]
fn semantic_errors_name_the_field() {
    let no_robots = BASE.replace("[[robots]]\nname = \"arm\"\nmodel = \"panda\"\nbase = { xyz = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.5] }\n", "robots = []\n");
    assert!(
        toml_err(&no_robots)
            .starts_with("scenes/x.toml: robots: expected one or two robots, got 0")
    );
    let three = BASE.replace(
        "[[obstacles]]\nname = \"floor\"",
        "[[robots]]\nname = \"b\"\nmodel = \"ur5e\"\n[[robots]]\nname = \"c\"\nmodel = \"ur5e\"\n[[obstacles]]\nname = \"floor\"",
    );
    assert!(toml_err(&three).contains("robots: expected one or two robots, got 3"));
    let dup = BASE.replace("name = \"wall\"", "name = \"table\"");
    assert!(
        toml_err(&dup).starts_with("scenes/x.toml: obstacles[2].name: duplicate obstacle name")
    );
    let both = BASE.replace("model = \"panda\"", "model = \"panda\"\nurdf = \"a.urdf\"");
    assert!(toml_err(&both).starts_with("scenes/x.toml: robots[0]: give either `model` or `urdf`"));
    let neither = BASE.replace("model = \"panda\"\n", "");
    assert!(
        toml_err(&neither)
            .starts_with("scenes/x.toml: robots[0]: needs a non-empty `model` or `urdf`")
    );
    let rot = BASE.replace(
        "rpy = [0.0, 0.0, 0.5]",
        "rpy = [0.0, 0.0, 0.5], quat_xyzw = [0, 0, 0, 1]",
    );
    assert!(
        toml_err(&rot)
            .starts_with("scenes/x.toml: robots[0].base: give either `rpy` or `quat_xyzw`")
    );
    let zero_q = BASE.replace("rpy = [0.0, 0.0, 0.5]", "quat_xyzw = [0, 0, 0, 0]");
    assert!(
        toml_err(&zero_q)
            .starts_with("scenes/x.toml: robots[0].base.quat_xyzw: quaternion must be non-zero")
    );
    let two_sizes = BASE.replace(
        "size = [0.8, 0.6, 0.05]",
        "size = [0.8, 0.6, 0.05], half_extents = [1, 1, 1]",
    );
    assert!(
        toml_err(&two_sizes)
            .starts_with("scenes/x.toml: obstacles[1].shape: give either `size` or `half_extents`")
    );
    let no_size = BASE.replace("size = [0.8, 0.6, 0.05]", "");
    assert!(toml_err(&no_size).starts_with("scenes/x.toml: obstacles[1].shape: a box needs"));
    let plane_object = BASE.replace(
        "type = \"box\", half_extents = [0.05, 0.05, 0.05]",
        "type = \"plane\"",
    );
    assert!(
        toml_err(&plane_object)
            .starts_with("scenes/x.toml: object.shape.type: the object cannot be a plane")
    );
    let zero_normal = BASE.replace("type = \"plane\"", "type = \"plane\", normal = [0, 0, 0]");
    assert!(
        toml_err(&zero_normal)
            .starts_with("scenes/x.toml: obstacles[0].shape.normal: normal must be non-zero")
    );
}

#[test]
fn object_inside_an_obstacle_is_rejected() {
    // Centre inside the table.
    let e = toml_err(&BASE.replace("xyz = [0.6, 0.0, 0.45]", "xyz = [0.6, 0.0, 0.38]"));
    assert!(
        e.starts_with("scenes/x.toml: object: lies inside obstacles[1] (`table`)"),
        "{e}"
    );
    // Centre outside but the box sinks 3 cm into the table top (z = 0.4).
    let e = toml_err(&BASE.replace("xyz = [0.6, 0.0, 0.45]", "xyz = [0.6, 0.0, 0.42]"));
    assert!(
        e.contains("obstacles[1] (`table`)") && e.contains("penetrates it by 0.0300"),
        "{e}"
    );
    // Below the floor plane.
    let e = toml_err(&BASE.replace("xyz = [0.6, 0.0, 0.45]", "xyz = [0.0, 0.0, -0.5]"));
    assert!(e.contains("obstacles[0] (`floor`)"), "{e}");
    // A sphere whose centre is 3 cm above the floor plane (z = -0.01) with a 5 cm radius sinks 2 cm
    // into it (half-space vs. convex contact, the pair parry gets wrong in one argument order).
    let sphere = BASE
        .replace("xyz = [0.6, 0.0, 0.45]", "xyz = [0.0, 0.0, 0.02]")
        .replace(
            "type = \"box\", half_extents = [0.05, 0.05, 0.05]",
            "type = \"sphere\", radius = 0.05",
        );
    let e = toml_err(&sphere);
    assert!(
        e.contains("obstacles[0] (`floor`)") && e.contains("penetrates it by 0.0200"),
        "{e}"
    );
    let high = sphere.replace("xyz = [0.0, 0.0, 0.02]", "xyz = [0.0, 0.0, 0.9]");
    assert!(Scene::from_toml_str(&high, "x.toml", None).is_ok());
    // Resting exactly on the table is fine.
    assert!(Scene::from_toml_str(BASE, "x.toml", None).is_ok());
}

fn with_files(dir: &Path, extra: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(&format!("{BASE}{extra}"), "scenes/x.toml", Some(dir))
}

#[test]
fn missing_mesh_and_cloud_files_are_named() {
    let dir = tmpdir("missing");
    let e = with_files(
        &dir,
        "\n[[obstacles]]\nname = \"bin\"\nshape = { type = \"mesh\", file = \"meshes/bin.stl\" }\n",
    )
    .unwrap_err();
    assert!(matches!(e, SceneError::MissingFile { .. }));
    let msg = e.to_string();
    assert!(
        msg.starts_with("scenes/x.toml: obstacles[3].shape.file: file not found: ")
            && msg.ends_with("bin.stl"),
        "{msg}"
    );
    let e = with_files(&dir, "\n[point_cloud]\nfile = \"cloud.ply\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("scenes/x.toml: point_cloud.file: file not found"),
        "{e}"
    );
    let mesh_object = BASE.replace(
        "type = \"box\", half_extents = [0.05, 0.05, 0.05]",
        "type = \"mesh\", file = \"mug.obj\"",
    );
    let e = Scene::from_toml_str(&mesh_object, "scenes/x.toml", Some(&dir))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("scenes/x.toml: object.shape.file: file not found"),
        "{e}"
    );
    let urdf = BASE.replace("model = \"panda\"", "urdf = \"robots/arm.urdf\"");
    let e = Scene::from_toml_str(&urdf, "scenes/x.toml", Some(&dir))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("scenes/x.toml: robots[0].urdf: file not found"),
        "{e}"
    );
}

#[test]
fn bad_point_clouds_are_rejected_with_the_field() {
    let dir = tmpdir("clouds");
    // Empty PLY.
    std::fs::write(
        dir.join("empty.ply"),
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
    )
    .unwrap();
    let e = with_files(&dir, "\n[point_cloud]\nfile = \"empty.ply\"\n").unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SceneError::Cloud { .. }));
    assert!(
        msg.starts_with("scenes/x.toml: point_cloud.file: ")
            && msg.ends_with("point cloud is empty"),
        "{msg}"
    );
    // NaN in PLY.
    std::fs::write(
        dir.join("nan.ply"),
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 nan 0\n",
    )
    .unwrap();
    let msg = with_files(&dir, "\n[point_cloud]\nfile = \"nan.ply\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("point_cloud.file") && msg.contains("point 1 is not finite"),
        "{msg}"
    );
    // Wrong NPY shape.
    let h = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }\n";
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    b.extend_from_slice(&[0u8; 32]);
    std::fs::write(dir.join("wrong.npy"), b).unwrap();
    let msg = with_files(&dir, "\n[point_cloud]\nfile = \"wrong.npy\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("point_cloud.file")
            && msg.contains("expected an array of shape (N, 3), got (2, 2)"),
        "{msg}"
    );
    // Unsupported extension.
    std::fs::write(dir.join("c.xyz"), "0 0 0\n").unwrap();
    let msg = with_files(&dir, "\n[point_cloud]\nfile = \"c.xyz\"\n")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("unsupported point-cloud format"), "{msg}");
}

#[test]
fn scene_with_mesh_obstacle_and_cloud_loads_and_transforms_the_cloud() {
    let dir = tmpdir("full");
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    mesh::save_stl_binary(
        &box_mesh(Vector3::new(0.25, 0.25, 0.125)),
        &dir.join("meshes/crate.stl"),
    )
    .unwrap();
    let cloud = PointCloud::new(
        vec![Point3::new(0.0, 0.0, 0.0), Point3::new(0.01, 0.0, 0.0)],
        None,
    )
    .unwrap();
    cloud::save_ply(
        &cloud,
        &dir.join("obj.ply"),
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
    let extra = "\n[[obstacles]]\nname = \"crate\"\npose = { xyz = [0.0, 1.0, 0.125] }\n\
                 shape = { type = \"mesh\", file = \"meshes/crate.stl\", scale = 2.0 }\n\
                 [point_cloud]\nfile = \"obj.ply\"\npose = { xyz = [0.6, 0.0, 0.45] }\n";
    let s = with_files(&dir, extra).unwrap();
    let crate_idx = s.obstacle_index("crate").unwrap();
    // Scaled by 2: half height 0.25, top at z = 0.375.
    let d = s.obstacles()[crate_idx].signed_distance(&Point3::new(0.0, 1.0, 0.5));
    assert!((d - 0.125).abs() < 1e-9, "{d}");
    assert!(s.obstacles()[crate_idx].signed_distance(&Point3::new(0.0, 1.0, 0.2)) < 0.0);
    let pc = s.point_cloud().unwrap();
    assert_eq!(pc.points()[1], Point3::new(0.61, 0.0, 0.45));
    let v = s
        .object_clearance(&[Point3::new(0.6, 0.0, 0.55)], &[0.05], 1)
        .unwrap()
        .unwrap();
    assert!((v - 0.05).abs() < 1e-12, "{v}");
}

#[test]
fn garbage_never_panics() {
    let inputs = [
        "",
        "[[robots]]",
        "robots = 3",
        "[object]\nshape = 1",
        "\u{0}\u{1}",
        "[[obstacles]]\nshape = { type = 5 }",
        "robots = [{ name = \"a\", model = \"p\", base = { xyz = [1, 2] } }]\n[object]\nshape = { type = \"sphere\", radius = 1 }",
        "robots = [{ name = \"a\", model = \"p\" }]\n[object]\nshape = { type = \"mesh\", file = \"\" }",
        "robots = [{ name = \"a\", model = \"p\" }]\n[object]\nshape = { type = \"mesh\", file = \"x.obj\", scale = \"big\" }",
    ];
    for t in inputs {
        assert!(Scene::from_toml_str(t, "g.toml", None).is_err(), "{t:?}");
        assert!(Scene::from_json_str(t, "g.json", None).is_err(), "{t:?}");
    }
    // Truncations of a valid file.
    for cut in (0..BASE.len()).step_by(7) {
        let _ = Scene::from_toml_str(&BASE[..cut], "g.toml", None);
    }
}

#[test]
fn complete_examples_in_the_docs_parse() {
    let doc = include_str!("../../../../../docs/scenes.md");
    let mut parsed = 0;
    for (lang, block) in doc
        .split("```")
        .skip(1)
        .step_by(2)
        .filter_map(|b| b.split_once('\n'))
    {
        let complete = block.contains("[object]") || block.contains("\"object\"");
        match lang.trim() {
            "toml" if complete => {
                SceneFile::from_toml_str(block, "docs").unwrap_or_else(|e| panic!("{e}\n{block}"));
                parsed += 1;
            }
            "json" if complete => {
                SceneFile::from_json_str(block, "docs").unwrap_or_else(|e| panic!("{e}\n{block}"));
                parsed += 1;
            }
            _ => {}
        }
    }
    assert_eq!(parsed, 3, "two TOML examples and one JSON example");
}
