//! Spheres derived from URDF collision primitives, and hand-written files overriding them.

use grasp_core::robot::{Frame, Robot, SphereModel, builtin, urdf::parse_urdf_str};
use nalgebra::{Isometry3, Vector3};

const ARM: &str = r#"<robot name="boxy">
  <link name="base"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="arm">
    <collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.5"/></geometry></collision>
    <collision><geometry><mesh filename="package://x/arm.stl"/></geometry></collision>
  </link>
  <link name="ball"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.03"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="jb" type="fixed"><parent link="arm"/><child link="ball"/><origin xyz="0.5 0 0"/></joint>
</robot>"#;

fn covered(robot: &Robot, q: &[f64], p: &Vector3<f64>) -> bool {
    let c = robot
        .sphere_centres(&Isometry3::identity(), q, 0.0)
        .unwrap();
    c.iter()
        .zip(robot.sphere_radii())
        .any(|(c, r)| (p - c.coords).norm() <= r + 1e-12)
}

#[test]
fn primitives_become_covering_spheres_and_meshes_are_reported() {
    let model = parse_urdf_str(ARM, "boxy.urdf").unwrap();
    let robot = Robot::from_urdf_str(ARM, "boxy.urdf", "base", "ball").unwrap();
    let (_, skipped) =
        SphereModel::from_urdf_collision(&model, "boxy.urdf", robot.chain()).unwrap();
    assert_eq!(skipped.len(), 1);
    assert!(skipped[0].contains("arm.stl"));
    let s = robot.spheres().spheres();
    assert!(s.iter().any(|s| s.link == "base") && s.iter().any(|s| s.link == "arm"));
    // The fixed child "ball" is an attached link; its sphere is kept exactly.
    assert!(
        s.iter()
            .any(|s| s.link == "ball" && (s.radius - 0.03).abs() < 1e-15)
    );
    for q in [0.0, 0.7, -1.5] {
        // Base box corners (do not move) and the arm cylinder's rim (moves with j1).
        for (x, y, z) in [(0.1, 0.1, 0.0), (-0.1, 0.1, 0.1), (0.1, -0.1, 0.1)] {
            assert!(covered(&robot, &[q], &Vector3::new(x, y, z)));
        }
        let arm = Frame::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, q, 0.0]);
        for (x, y, z) in [
            (0.0, 0.04, 0.0),
            (0.5, 0.0, 0.04),
            (0.25, -0.04, 0.0),
            (0.5, 0.0, 0.13),
        ] {
            assert!(
                covered(&robot, &[q], &arm.transform_vec(&Vector3::new(x, y, z))),
                "q={q} ({x},{y},{z})"
            );
        }
        // A point well away from the geometry is not covered (the cover is not the whole world).
        assert!(!covered(
            &robot,
            &[q],
            &arm.transform_vec(&Vector3::new(0.25, 0.3, 0.0))
        ));
    }
}

#[test]
fn hand_written_file_overrides_derived_spheres() {
    let robot = Robot::from_urdf_str(ARM, "boxy.urdf", "base", "ball").unwrap();
    let file = "[[link]]\nname = 'arm'\nspheres = [{ center = [0.1, 0.0, 0.0], radius = 0.05 }]\n";
    let spheres = SphereModel::from_toml_str(file, "boxy_spheres.toml", robot.chain()).unwrap();
    let robot = robot.with_spheres(spheres);
    assert_eq!(robot.num_spheres(), 1);
    let c = robot
        .sphere_centres(&Isometry3::identity(), &[std::f64::consts::FRAC_PI_2], 0.0)
        .unwrap();
    // Rotating +90° about Y sends the arm's +X to −Z.
    assert!(
        (c[0].coords - Vector3::new(0.0, 0.0, 0.0)).norm() < 1e-12,
        "{:?}",
        c[0]
    );
}

#[test]
fn shipped_sphere_files_round_trip_through_serde() {
    let file: grasp_core::robot::SphereFile = toml::from_str(builtin::PANDA_SPHERES).unwrap();
    let again: grasp_core::robot::SphereFile =
        toml::from_str(&toml::to_string(&file).unwrap()).unwrap();
    assert_eq!(file, again);
    assert_eq!(file.robot, "panda");
}

#[test]
fn loading_from_a_file_path_matches_the_embedded_robot() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda.urdf");
    let r = Robot::from_urdf_file(path, "panda_link0", "panda_link8").unwrap();
    let p = builtin::panda();
    assert_eq!(r.chain().source(), path);
    assert_eq!(r.chain().joints(), p.chain().joints());
    assert_eq!(r.chain().variables(), p.chain().variables());
    assert_eq!(r.chain().links(), p.chain().links());
    // No <collision> in the shipped URDF: the Panda's spheres come from panda_spheres.toml.
    assert!(r.spheres().is_empty());
}
