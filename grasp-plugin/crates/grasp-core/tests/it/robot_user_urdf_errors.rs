//! Bad user-URDF robots in scene files (issue 28): each gives an error naming the file and the
//! field, link, package or folder at fault; none panics.

use grasp_core::reward::robot_for_placement_with;
use grasp_core::scene::Scene;

use crate::user_urdf_fixtures::{PANDA_SRDF, TempDir, panda_with_meshes, toml_path};

/// A scene file in `dir` with one robot whose keys are `robot_keys` (TOML lines).
fn scene_text(robot_keys: &str) -> String {
    format!(
        "[[robots]]\nname = \"arm\"\n{robot_keys}\n\n[object]\npose = {{ xyz = [0.5, 0.0, 0.3] }}\nshape = {{ type = \"box\", size = [0.05, 0.05, 0.1] }}\n"
    )
}

/// Loads the scene and builds its robot; the error text of whichever step fails.
fn robot_error(dir: &TempDir, robot_keys: &str) -> String {
    let path = dir.write("scene.toml", &scene_text(robot_keys));
    let scene = match Scene::load(&path) {
        Ok(s) => s,
        Err(e) => return e.to_string(),
    };
    match robot_for_placement_with(&scene.robots()[0], None) {
        Ok(_) => panic!("expected an error for {robot_keys}"),
        Err(e) => e.to_string(),
    }
}

/// A two-link arm whose `l1` has the collision mesh `mesh`.
fn small_urdf(mesh: &str) -> String {
    format!(
        r#"<robot name="small">
  <link name="l0"/>
  <link name="l1"><collision><geometry><mesh filename="{mesh}"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#
    )
}

fn keys(urdf: &str, extra: &str) -> String {
    format!("urdf = \"{urdf}\"\nbase_link = \"l0\"\ntip_link = \"l1\"\n{extra}")
}

#[test]
fn an_unknown_link_is_named_with_the_urdf() {
    let dir = TempDir::new("err_link");
    let urdf = panda_with_meshes(&dir);
    let e = robot_error(
        &dir,
        &format!(
            "urdf = {}\nbase_link = \"panda_link0\"\ntip_link = \"panda_link9\"",
            toml_path(&urdf)
        ),
    );
    assert!(e.contains("panda_link9") && e.contains("not found"), "{e}");
    assert!(e.contains("panda.urdf") && e.contains("robots[0]"), "{e}");
}

#[test]
fn a_missing_package_names_the_package_and_the_folders_searched() {
    let dir = TempDir::new("err_package");
    dir.write(
        "urdf/small.urdf",
        &small_urdf("package://no_such_pkg/meshes/l1.stl"),
    );
    dir.write(
        "pkgs/other_pkg/package.xml",
        "<package><name>other_pkg</name></package>",
    );
    let e = robot_error(&dir, &keys("urdf/small.urdf", "package_path = [\"pkgs\"]"));
    assert!(e.contains("ROS package 'no_such_pkg' not found"), "{e}");
    assert!(e.contains(&dir.join("pkgs").display().to_string()), "{e}");
    assert!(e.contains("link 'l1' collision 0"), "{e}");
    // A package_path entry that is not a folder is refused at load time, with its field.
    let e = robot_error(
        &dir,
        &keys("urdf/small.urdf", "package_path = [\"nowhere\"]"),
    );
    assert!(
        e.contains("robots[0].package_path[0]") && e.contains("folder not found"),
        "{e}"
    );
}

#[test]
fn a_missing_mesh_file_is_named() {
    let dir = TempDir::new("err_mesh");
    dir.write("urdf/small.urdf", &small_urdf("meshes/missing_link.stl"));
    let e = robot_error(&dir, &keys("urdf/small.urdf", ""));
    assert!(e.contains("mesh file not found"), "{e}");
    assert!(
        e.contains(
            &dir.join("urdf/meshes/missing_link.stl")
                .display()
                .to_string()
        ),
        "{e}"
    );
}

#[test]
fn a_collada_mesh_asks_for_a_conversion() {
    let dir = TempDir::new("err_dae");
    dir.write("urdf/small.urdf", &small_urdf("meshes/l1.dae"));
    dir.write("urdf/meshes/l1.dae", "<COLLADA/>");
    let e = robot_error(&dir, &keys("urdf/small.urdf", ""));
    assert!(
        e.contains("Collada meshes are not supported yet: convert"),
        "{e}"
    );
    assert!(e.contains("l1.dae") && e.contains("to STL or OBJ"), "{e}");
}

#[test]
fn an_srdf_pair_with_an_unknown_link_is_named() {
    let dir = TempDir::new("err_srdf");
    let urdf = panda_with_meshes(&dir);
    let srdf = dir.write(
        "panda/bad.srdf",
        &PANDA_SRDF.replace("link2=\"panda_hand\"", "link2=\"panda_link42\""),
    );
    let base = format!(
        "urdf = {}\nbase_link = \"panda_link0\"\ntip_link = \"panda_link8\"\nspheres = {}\n",
        toml_path(&urdf),
        toml_path(&crate::user_urdf_fixtures::robots_dir().join("panda_spheres.toml"))
    );
    let e = robot_error(&dir, &format!("{base}srdf = {}", toml_path(&srdf)));
    assert!(e.contains("bad.srdf") && e.contains("panda_link42"), "{e}");
    assert!(e.contains("line 6"), "{e}");
    // Malformed XML and a missing attribute are named too.
    let broken = dir.write(
        "panda/broken.srdf",
        "<robot><disable_collisions link1=\"a\"/></robot>",
    );
    let e = robot_error(&dir, &format!("{base}srdf = {}", toml_path(&broken)));
    assert!(
        e.contains("broken.srdf") && e.contains("needs both `link1` and `link2`"),
        "{e}"
    );
    let e = robot_error(&dir, &format!("{base}srdf = \"panda/none.srdf\""));
    assert!(
        e.contains("robots[0].srdf") && e.contains("none.srdf"),
        "{e}"
    );
}

#[test]
fn cycles_and_bad_limits_in_the_urdf_reach_the_user_with_the_file() {
    let dir = TempDir::new("err_urdf");
    let cycle = r#"<robot name="loop">
  <link name="l0"/><link name="l1"/><link name="l2"/>
  <joint name="a" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="b" type="revolute"><parent link="l2"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    dir.write("cycle.urdf", cycle);
    let e = robot_error(&dir, &keys("cycle.urdf", ""));
    assert!(
        e.contains("cycle.urdf") && e.contains("kinematic cycle"),
        "{e}"
    );
    let limits = small_urdf("x.stl").replace("lower=\"-1\" upper=\"1\"", "lower=\"2\" upper=\"1\"");
    dir.write("limits.urdf", &limits);
    let e = robot_error(&dir, &keys("limits.urdf", ""));
    assert!(
        e.contains("limits.urdf") && e.contains("lower limit 2 > upper limit 1"),
        "{e}"
    );
}

#[test]
fn scene_keys_are_checked_with_their_field() {
    let dir = TempDir::new("err_keys");
    dir.write("small.urdf", &small_urdf("x.stl"));
    let cases = [
        (
            "urdf = \"small.urdf\"\ntip_link = \"l1\"",
            "scene.toml: robots[0]: URDF source ",
        ),
        (
            &keys("small.urdf", "").replace("\"l0\"", "\" \""),
            "robots[0].base_link: must not be empty",
        ),
        (
            "model = \"panda\"\nbase_link = \"l0\"",
            "robots[0].base_link: only for a `urdf` robot",
        ),
        (
            &keys("small.urdf", "gripper_mount = { xyz = [0, 0, 0.1] }") as &str,
            "robots[0].gripper_mount: needs a `gripper`",
        ),
        (
            &keys("small.urdf", "home = [0.0, nan]"),
            "robots[0].home[1]",
        ),
        (
            &keys("small.urdf", "base_lnk = \"x\""),
            "unknown field `base_lnk`",
        ),
        (
            &keys("small.urdf", "gripper = \"my_hand\""),
            "unknown gripper 'my_hand'",
        ),
    ];
    dir.write("x.stl", "solid x\nendsolid x\n");
    for (robot, expected) in cases {
        let e = robot_error(&dir, robot);
        assert!(e.contains(expected), "{robot}: {e}");
    }
    let e = robot_error(&dir, "urdf = \"small.urdf\"\nbase_link = \"l0\"");
    assert!(
        e.contains("small.urdf needs explicit base/tip links"),
        "{e}"
    );
}
