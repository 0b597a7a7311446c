//! A user's own URDF robot from a scene file (issue 28): the shipped Panda written as a user's
//! URDF (its collision meshes beside it, an SRDF, the shipped sphere file, the Franka Hand)
//! evaluates exactly like the built-in `panda`; a UR5e description whose meshes are
//! `package://` URIs resolves through the scene's `package_path` and through a
//! `ROS_PACKAGE_PATH` value, with spheres derived from its meshes.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use grasp_core::grasp::antipodal::{AntipodalConfig, SolidObject, sample_grasps};
use grasp_core::object::{DEFAULT_DENSITY, Object, SampleOptions};
use grasp_core::reward::exact::{ExactArm, Judge};
use grasp_core::reward::{
    ArmPlacement, EvaluatorOptions, SingleArmEvaluator, robot_for_placement,
    robot_for_placement_with,
};
use grasp_core::robot::cover::depth_inside;
use grasp_core::robot::{Frame, builtin};
use grasp_core::scene::builtin as scenes;
use grasp_core::scene::{ObjectGeometry, RobotSpec, Scene, SceneFile};
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::user_urdf_fixtures::{
    PANDA_SRDF, TempDir, UR5E_MESHES, panda_with_meshes, robots_dir, ur5e_package,
};

/// The built-in scene `name` with its robots replaced by `robot(i, spec)`, written as TOML into
/// `dir` and loaded from there.
fn scene_with_robots(
    dir: &TempDir,
    name: &str,
    robot: impl Fn(usize, &RobotSpec) -> RobotSpec,
) -> Scene {
    let mut spec = SceneFile::from_toml_str(scenes::source(name).unwrap(), name).unwrap();
    spec.robots = spec
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| robot(i, r))
        .collect();
    let path = dir.write("scenes/scene.toml", &spec.to_toml_string().unwrap());
    Scene::load(&path).unwrap()
}

/// Object-frame antipodal grasps of the scene object with `robot`'s gripper, in the world.
fn grasp_poses(scene: &Scene, n: usize) -> Vec<Isometry3<f64>> {
    let ObjectGeometry::Procedural { spec, .. } = &scene.object().geometry else {
        panic!("curated scenes use procedural objects");
    };
    let object = Object::from_spec(spec, DEFAULT_DENSITY).unwrap();
    let robot = builtin::panda();
    let mut rng = StdRng::seed_from_u64(5);
    let cloud = object
        .sample_surface(&SampleOptions::new(800), &mut rng)
        .unwrap();
    let surface: Vec<_> = cloud
        .points()
        .iter()
        .copied()
        .zip(cloud.normals().unwrap().iter().copied())
        .collect();
    let solid = SolidObject::new(object.mesh()).unwrap();
    let grasps = sample_grasps(
        &solid,
        &surface,
        robot.gripper().unwrap(),
        &AntipodalConfig::default(),
        &mut rng,
    );
    let world = scene.object().pose;
    grasps.iter().take(n).map(|g| world * g.pose).collect()
}

const PANDA_HOME: [f64; 7] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

/// The Panda as a user's URDF robot: meshes beside the URDF, the SRDF of the built-in list, the
/// shipped sphere file, the Franka Hand and Franka's ready pose as home.
fn user_panda(dir: &TempDir, r: &RobotSpec) -> RobotSpec {
    let urdf = panda_with_meshes(dir);
    let srdf = dir.write("panda/panda.srdf", PANDA_SRDF);
    RobotSpec {
        name: r.name.clone(),
        urdf: Some(urdf.display().to_string()),
        base_link: Some("panda_link0".into()),
        tip_link: Some("panda_link8".into()),
        srdf: Some(srdf.display().to_string()),
        spheres: Some(
            robots_dir()
                .join("panda_spheres.toml")
                .display()
                .to_string(),
        ),
        gripper: Some("franka_hand".into()),
        home: Some(PANDA_HOME.to_vec()),
        base: r.base.clone(),
        ..RobotSpec::default()
    }
}

#[test]
fn the_panda_as_a_user_urdf_evaluates_like_the_builtin_panda() {
    let dir = TempDir::new("panda_same");
    let builtin_scene = scenes::load("single_shelf_top").unwrap();
    let user_scene = scene_with_robots(&dir, "single_shelf_top", |_, r| user_panda(&dir, r));
    let options = EvaluatorOptions::default();
    let reference =
        SingleArmEvaluator::from_scene(&builtin_scene, ArmPlacement::Only, &options).unwrap();
    let user = SingleArmEvaluator::from_scene(&user_scene, ArmPlacement::Only, &options).unwrap();

    assert_eq!(user.robot().name(), "panda");
    assert_eq!(user.robot().home(), reference.robot().home());
    assert_eq!(user.robot().spheres(), reference.robot().spheres());
    assert_eq!(user.robot().mount(), reference.robot().mount());
    assert_eq!(user.self_collision(), reference.self_collision());
    assert_eq!(user.judges(), reference.judges());
    assert_eq!(user.judges().env, Judge::MeshHulls);
    let exact = |ev: &SingleArmEvaluator| {
        let r = ev.robot();
        let e = ExactArm::new(r, r.gripper().unwrap().max_opening)
            .unwrap()
            .unwrap();
        format!("{e:?}")
    };
    assert_eq!(exact(&user), exact(&reference));

    let poses = grasp_poses(&builtin_scene, 120);
    assert!(poses.len() >= 60, "only {} grasps", poses.len());
    let (a, b) = (
        reference.evaluate_final(&poses),
        user.evaluate_final(&poses),
    );
    assert_eq!(
        a, b,
        "the user's Panda must give the built-in Panda's evaluations"
    );
    let feasible = a.iter().filter(|e| e.verdicts.feasible).count();
    let reachable = a.iter().filter(|e| e.verdicts.reachable).count();
    assert!(
        feasible > 0 && feasible < a.len(),
        "feasible {feasible} / {}",
        a.len()
    );
    assert!(
        reachable > feasible,
        "reachable {reachable}, feasible {feasible}"
    );
}

#[test]
fn the_shipped_panda_urdf_needs_spheres_and_is_then_judged_on_them() {
    let dir = TempDir::new("panda_shipped");
    let shipped = robots_dir().join("panda.urdf").display().to_string();
    let without = |r: &RobotSpec| RobotSpec {
        name: r.name.clone(),
        urdf: Some(shipped.clone()),
        base_link: Some("panda_link0".into()),
        tip_link: Some("panda_link8".into()),
        gripper: Some("franka_hand".into()),
        base: r.base.clone(),
        ..RobotSpec::default()
    };
    let scene = scene_with_robots(&dir, "single_shelf_top", |_, r| without(r));
    let err = robot_for_placement(&scene.robots()[0])
        .unwrap_err()
        .to_string();
    assert!(err.contains("no collision geometry"), "{err}");
    assert!(
        err.contains("panda.urdf") && err.contains("robots[0]"),
        "{err}"
    );

    let with = |r: &RobotSpec| RobotSpec {
        spheres: Some(
            robots_dir()
                .join("panda_spheres.toml")
                .display()
                .to_string(),
        ),
        ..without(r)
    };
    let scene = scene_with_robots(&dir, "single_shelf_top", |_, r| with(r));
    let ev =
        SingleArmEvaluator::from_scene(&scene, ArmPlacement::Only, &EvaluatorOptions::default())
            .unwrap();
    assert_eq!(ev.judges().env, Judge::Spheres);
    assert_eq!(ev.robot().spheres(), builtin::panda().spheres());
}

/// The UR5e package placed in a scene through `package_path` (relative to the scene file) or
/// through nothing (so that only a `ROS_PACKAGE_PATH` value can find it).
fn ur5e_scene(dir: &TempDir, package_path: bool) -> Scene {
    let (ws, urdf) = ur5e_package(dir);
    assert!(ws.is_dir() && urdf.is_file());
    scene_with_robots(dir, "single_shelf_top_ur5e", |_, r| RobotSpec {
        name: r.name.clone(),
        urdf: Some("../ws/src/ur_pkg/urdf/ur5e.urdf".into()),
        base_link: Some("base".into()),
        tip_link: Some("tool0".into()),
        gripper: Some("robotiq_2f85".into()),
        home: Some(builtin::ur5e().home().to_vec()),
        package_path: if package_path {
            vec!["../ws".into()]
        } else {
            Vec::new()
        },
        base: r.base.clone(),
        ..RobotSpec::default()
    })
}

#[test]
fn a_ur5e_with_package_meshes_resolves_through_package_path_and_ros_package_path() {
    let dir = TempDir::new("ur5e_package");
    let scene = ur5e_scene(&dir, true);
    let placement = &scene.robots()[0];
    // The scene's package_path finds it; a ROS_PACKAGE_PATH value is not needed.
    let robot = robot_for_placement_with(placement, None).unwrap();
    let reference = builtin::ur5e();
    assert_eq!(robot.dof(), 6);
    let q = reference.home();
    let (a, b) = (
        robot.fk_tool(&placement.base, q).unwrap(),
        reference.fk_tool(&placement.base, q).unwrap(),
    );
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
    let d = robot.collision_description().unwrap();
    assert_eq!(d.link_meshes.len(), UR5E_MESHES.len());
    // Derived spheres: every mesh vertex is at least the cover's margin inside its link's balls.
    for (link, mesh) in &d.link_meshes {
        let balls: Vec<_> = robot
            .spheres()
            .spheres()
            .iter()
            .filter(|s| &s.link == link)
            .map(|s| (s.center_in_link, s.radius))
            .collect();
        assert!(!balls.is_empty(), "{link} has no spheres");
        for v in &mesh.vertices {
            assert!(
                depth_inside(&balls, &v.coords) >= 0.005 - 1e-9,
                "{link} {v}"
            );
        }
    }
    let ev = SingleArmEvaluator::new(
        robot,
        &scene,
        ArmPlacement::Only,
        &EvaluatorOptions::default(),
    )
    .unwrap();
    assert_eq!(ev.judges().env, Judge::MeshHulls);
    assert_eq!(ev.judges().self_collision, Judge::MeshHulls);

    // Without package_path, a ROS_PACKAGE_PATH value (colon-separated, empty entries and a
    // missing folder skipped over) finds the same package.
    let scene = ur5e_scene(&dir, false);
    let placement = &scene.robots()[0];
    let err = robot_for_placement_with(placement, None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("ROS package 'ur_description' not found"),
        "{err}"
    );
    let ros = format!("/nonexistent/s2g::{}", dir.join("ws").display());
    let robot = robot_for_placement_with(placement, Some(&ros)).unwrap();
    assert_eq!(robot.collision_description().unwrap().link_meshes.len(), 7);
    let base = Frame::from_isometry(&placement.base);
    assert!(robot.fk_tool_frame(&base, reference.home()).is_ok());
}

#[test]
fn collision_primitives_become_circumscribed_meshes_and_spheres() {
    let dir = TempDir::new("primitives");
    let geometry = [
        r#"<box size="0.1 0.08 0.3"/>"#,
        r#"<cylinder radius="0.05" length="0.2"/>"#,
        r#"<sphere radius="0.04"/>"#,
        r#"<capsule radius="0.03" length="0.1"/>"#,
    ];
    let collisions: String = geometry
        .iter()
        .enumerate()
        .map(|(k, g)| {
            format!(
                "<collision><origin xyz=\"0 0 {}\" rpy=\"0.1 0 0\"/><geometry>{g}</geometry></collision>",
                0.1 * k as f64
            )
        })
        .collect();
    let urdf = format!(
        r#"<robot name="prims">
  <link name="l0"/>
  <link name="l1">{collisions}</link>
  <link name="l2"/>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>"#
    );
    let path = dir.write("prims.urdf", &urdf);
    let robot = grasp_core::robot::UrdfRobotConfig::new(&path, "l0", "l2")
        .load()
        .unwrap();
    let meshes = &robot.collision_description().unwrap().link_meshes;
    assert_eq!(meshes.len(), 4);
    // Circumscribed: no rim vertex of the cylinder (the caps' centres aside) is closer to the
    // axis than the radius (its polygon's edge midpoints are exactly at the radius).
    let (_, cylinder) = &meshes[1];
    let frame = Frame::from_xyz_rpy([0.0, 0.0, 0.1], [0.1, 0.0, 0.0]).to_isometry();
    for v in &cylinder.vertices {
        let local = frame.inverse_transform_point(v);
        let radial = local.coords.xy().norm();
        assert!(!(1e-9..0.05 - 1e-12).contains(&radial), "{local}");
    }
    assert!(robot.spheres().spheres().iter().all(|s| s.link == "l1"));
    assert!(!robot.spheres().is_empty());
    let exact = ExactArm::new(&robot, 0.0)
        .unwrap()
        .expect("meshes give an exact model");
    assert_eq!(exact.num_self_pairs(), 0);
}
