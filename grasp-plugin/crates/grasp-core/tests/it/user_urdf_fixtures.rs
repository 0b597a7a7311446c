//! Fixtures of the user-URDF tests: temporary folders holding a Panda and a UR5e description
//! with the shipped collision meshes, as a user's own files would be laid out.

use std::path::{Path, PathBuf};

use grasp_core::robot::builtin::{PANDA_URDF, UR5E_URDF};

/// The shipped robot assets folder (`grasp-plugin/robots`).
pub fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// A fresh, empty temporary folder for one test (removed by [`TempDir`]'s drop).
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// Creates `…/s2g_user_urdf_<pid>_<tag>`.
    pub fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("s2g_user_urdf_{}_{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    /// A path inside the folder.
    pub fn join(&self, rel: &str) -> PathBuf {
        self.0.join(rel)
    }

    /// Writes `text` to `rel` (creating folders).
    pub fn write(&self, rel: &str, text: &str) -> PathBuf {
        let p = self.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Copies a shipped file (relative to [`robots_dir`]) to `rel`.
    pub fn copy_shipped(&self, shipped: &str, rel: &str) -> PathBuf {
        let p = self.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::copy(robots_dir().join(shipped), &p).unwrap();
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `urdf` with `<link name="L"/>` replaced by a link with one mesh collision element for every
/// `(L, filename)` in `meshes`.
pub fn with_collision_meshes(urdf: &str, meshes: &[(&str, String)]) -> String {
    let mut out = urdf.to_string();
    for (link, file) in meshes {
        let empty = format!("<link name=\"{link}\"/>");
        assert!(out.contains(&empty), "{link} is not an empty link");
        out = out.replace(
            &empty,
            &format!(
                "<link name=\"{link}\"><collision><geometry><mesh filename=\"{file}\"/></geometry></collision></link>"
            ),
        );
    }
    out
}

/// The Panda's arm links and their mesh files under `meshes/panda/`.
pub const PANDA_MESHES: [(&str, &str); 8] = [
    ("panda_link0", "link0.stl"),
    ("panda_link1", "link1.stl"),
    ("panda_link2", "link2.stl"),
    ("panda_link3", "link3.stl"),
    ("panda_link4", "link4.stl"),
    ("panda_link5", "link5.stl"),
    ("panda_link6", "link6.stl"),
    ("panda_link7", "link7.stl"),
];

/// The UR5e's links and their mesh files under `meshes/ur5e/` (as `robot/meshes.rs` maps them).
pub const UR5E_MESHES: [(&str, &str); 7] = [
    ("base", "base.stl"),
    ("shoulder_link", "shoulder.stl"),
    ("upper_arm_link", "upperarm.stl"),
    ("forearm_link", "forearm.stl"),
    ("wrist_1_link", "wrist1.stl"),
    ("wrist_2_link", "wrist2.stl"),
    ("wrist_3_link", "wrist3.stl"),
];

/// The shipped Panda URDF with the shipped collision meshes, copied next to it and referenced
/// by relative paths (`meshes/linkN.stl`); returns the URDF's path.
pub fn panda_with_meshes(dir: &TempDir) -> PathBuf {
    for (_, f) in PANDA_MESHES {
        dir.copy_shipped(&format!("meshes/panda/{f}"), &format!("panda/meshes/{f}"));
    }
    let meshes: Vec<(&str, String)> = PANDA_MESHES
        .iter()
        .map(|(l, f)| (*l, format!("meshes/{f}")))
        .collect();
    dir.write(
        "panda/panda.urdf",
        &with_collision_meshes(PANDA_URDF, &meshes),
    )
}

/// The SRDF that disables the link pairs the built-in Panda model skips
/// (`reward::default_ignored_links("panda")`; its gripper pseudo-link is the hand below the tip).
pub const PANDA_SRDF: &str = r#"<?xml version="1.0"?>
<robot name="panda">
  <group name="panda_arm"><chain base_link="panda_link0" tip_link="panda_link8"/></group>
  <disable_collisions link1="panda_link3" link2="panda_link5" reason="Default"/>
  <disable_collisions link1="panda_link5" link2="panda_link7" reason="Default"/>
  <disable_collisions link1="panda_link5" link2="panda_hand" reason="Default"/>
</robot>
"#;

/// A ROS package tree `ws/src/ur_pkg/` declaring the package `ur_description` (folder name and
/// package name differ on purpose), with the UR5e URDF referencing its meshes as
/// `package://ur_description/meshes/ur5e/FILE`; returns (workspace folder, URDF path).
pub fn ur5e_package(dir: &TempDir) -> (PathBuf, PathBuf) {
    dir.write(
        "ws/src/ur_pkg/package.xml",
        "<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name>ur_description</name>\n  <version>1.0.0</version>\n</package>\n",
    );
    for (_, f) in UR5E_MESHES {
        dir.copy_shipped(
            &format!("meshes/ur5e/{f}"),
            &format!("ws/src/ur_pkg/meshes/ur5e/{f}"),
        );
    }
    let meshes: Vec<(&str, String)> = UR5E_MESHES
        .iter()
        .map(|(l, f)| (*l, format!("package://ur_description/meshes/ur5e/{f}")))
        .collect();
    let urdf = dir.write(
        "ws/src/ur_pkg/urdf/ur5e.urdf",
        &with_collision_meshes(UR5E_URDF, &meshes),
    );
    (dir.join("ws"), urdf)
}

/// A TOML string literal of a path.
pub fn toml_path(p: &Path) -> String {
    format!("{:?}", p.display().to_string())
}
