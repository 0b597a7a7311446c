//! The open gripper against the object (issue 26, item 3): a finger that starts inside the
//! object is rejected and scores lower than the same grasp backed off; a grasp whose object sits
//! between the open fingers is not penalised; the cloud judge equals brute force.

use grasp_core::reward::open_gripper::{ExactObject, OPEN_GRIPPER_TOLERANCE, OpenGripper};
use grasp_core::reward::{
    ArmPlacement, CloudSource, EvaluatorOptions, GraspEvaluation, SingleArmEvaluator,
};
use grasp_core::robot::{Gripper, builtin};
use grasp_core::scene::{CloudIndex, PointCloud, Scene};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// A Panda at the origin and a box on a plinth in front of it. `size_x` is the box's extent
/// along the world X axis, which the top grasps below close along: 10 cm is wider than the
/// Franka Hand's 8 cm stroke, so its open fingers land on the box's top face; 4 cm fits between
/// them.
fn scene(size_x: f64) -> Scene {
    let toml = format!(
        r#"
name = "open_gripper_test"
[[robots]]
name = "arm"
model = "panda"
base = {{ xyz = [0.0, 0.0, 0.0] }}

[[obstacles]]
name = "floor"
pose = {{ xyz = [0.0, 0.0, -0.001] }}
shape = {{ type = "plane" }}

[object]
name = "block"
pose = {{ xyz = [0.5, 0.0, 0.3] }}
shape = {{ type = "box", size = [{size_x}, 0.04, 0.04] }}
"#
    );
    Scene::from_toml_str(&toml, "open_gripper_test", None).unwrap()
}

const TOP_FACE_Z: f64 = 0.32;

/// A top grasp (approach −Z, closing along X) whose fingertips are at height `tip_z`.
fn top_grasp(tip_z: f64) -> Isometry3<f64> {
    let depth = Gripper::franka_hand().fingertip_depth;
    Isometry3::from_parts(
        Translation3::new(0.5, 0.0, tip_z + depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

fn evaluate(scene: &Scene, cloud: CloudSource, pose: Isometry3<f64>) -> GraspEvaluation {
    let opts = EvaluatorOptions {
        cloud,
        ..Default::default()
    };
    let eval = SingleArmEvaluator::new(builtin::panda(), scene, ArmPlacement::Only, &opts).unwrap();
    eval.evaluate(&[pose]).remove(0)
}

fn sampled() -> CloudSource {
    CloudSource::Sampled { points: 2048 }
}

#[test]
fn a_finger_inside_the_object_is_rejected_and_scores_below_the_backed_off_grasp() {
    let wide = scene(0.10);
    let inside = evaluate(&wide, sampled(), top_grasp(TOP_FACE_Z - 0.005));
    let backed = evaluate(&wide, sampled(), top_grasp(TOP_FACE_Z + 0.005));
    for e in [&inside, &backed] {
        assert!(
            e.verdicts.reachable,
            "the test grasps must be reachable: {e:?}"
        );
    }
    let m = inside.measures.as_ref().unwrap();
    assert!(
        m.d_grip.unwrap() < -0.004,
        "d_grip of fingers 5 mm deep: {m:?}"
    );
    assert_eq!(m.gripper_in_object_solid, Some(true));
    assert!(!inside.verdicts.collision_free_object && !inside.verdicts.feasible);

    let b = backed.measures.as_ref().unwrap();
    assert!(b.d_grip.unwrap() > 0.004, "{b:?}");
    assert_eq!(b.gripper_in_object_solid, Some(false));
    assert!(backed.verdicts.collision_free_object);
    assert_eq!(backed.terms.grip, 0.0);
    // The backed-off grasp differs only by the grip term (and the IK residual, which both meet).
    assert!(inside.terms.grip < -0.7);
    assert!(
        inside.reward < backed.reward - 0.5,
        "{} vs {}",
        inside.reward,
        backed.reward
    );
}

#[test]
fn the_cloud_judges_when_the_object_has_no_solid() {
    // An open plate (not watertight: no solid) where the wide box's top face was, and a cloud
    // of it.
    let far = Scene::from_toml_str(
        r#"
name = "far"
[[robots]]
name = "arm"
model = "panda"
base = { xyz = [0.0, 0.0, 0.0] }
[object]
pose = { xyz = [0.5, 0.0, 0.3] }
shape = { type = "mesh", file = "tests/it/scenes/open_plate.obj" }
"#,
        "far",
        Some(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))),
    );
    let far = far.unwrap();
    let top: Vec<Point3<f64>> = (0..21)
        .flat_map(|i| {
            (0..5).map(move |j| {
                Point3::new(0.45 + 0.005 * i as f64, -0.02 + 0.01 * j as f64, TOP_FACE_Z)
            })
        })
        .collect();
    let cloud = CloudSource::Given(PointCloud::new(top, None).unwrap());
    let inside = evaluate(&far, cloud.clone(), top_grasp(TOP_FACE_Z - 0.005));
    let backed = evaluate(&far, cloud, top_grasp(TOP_FACE_Z + 0.005));
    let m = inside.measures.as_ref().unwrap();
    assert_eq!(m.gripper_in_object_solid, None);
    assert!(m.d_grip.unwrap() < -OPEN_GRIPPER_TOLERANCE);
    assert!(!inside.verdicts.collision_free_object);
    assert!(backed.verdicts.collision_free_object);
    assert!(inside.reward < backed.reward);
}

#[test]
fn an_object_between_the_open_fingers_costs_nothing() {
    let narrow = scene(0.04);
    // Fingertips 2 cm below the top face: the box is between the pads, clear of both.
    let e = evaluate(&narrow, sampled(), top_grasp(TOP_FACE_Z - 0.02));
    let m = e.measures.as_ref().unwrap();
    assert!(m.d_grip.unwrap() > 0.015, "{m:?}");
    assert_eq!(m.gripper_in_object_solid, Some(false));
    assert_eq!(e.terms.grip, 0.0);
    assert!(e.verdicts.collision_free_object);
    // Pushed down until the palm meets the top face, it is rejected.
    let palm = Gripper::franka_hand().palm;
    let palm_depth = palm.center.z + palm.half_extents.z;
    let tip_z = TOP_FACE_Z - (Gripper::franka_hand().fingertip_depth - palm_depth) - 0.004;
    let deep = evaluate(&narrow, sampled(), top_grasp(tip_z));
    assert!(!deep.verdicts.collision_free_object, "{:?}", deep.measures);
}

#[test]
fn cloud_clearance_equals_brute_force() {
    let gripper = OpenGripper::new(&Gripper::franka_hand(), 0.08).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    for trial in 0..20 {
        let points: Vec<Point3<f64>> = (0..500)
            .map(|_| {
                Point3::new(
                    rng.random_range(-0.15..0.15),
                    rng.random_range(-0.15..0.15),
                    rng.random_range(-0.05..0.25),
                )
            })
            .collect();
        let pose = Isometry3::from_parts(
            Translation3::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
            ),
            UnitQuaternion::from_euler_angles(
                rng.random_range(-3.0..3.0),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.0..3.0),
            ),
        );
        let brute = points
            .iter()
            .map(|p| gripper.signed_distance(&(pose.inverse() * p).coords))
            .fold(f64::INFINITY, f64::min);
        let index = CloudIndex::new(&PointCloud::new(points, None).unwrap());
        assert_eq!(
            gripper.cloud_clearance(&index, &pose),
            brute,
            "trial {trial}"
        );
    }
}

#[test]
fn the_exact_judge_sees_a_finger_buried_where_no_cloud_point_is() {
    // The object's solid knows its far side, which a single view's cloud does not.
    let wide = scene(0.10);
    let solid = ExactObject::new(wide.object()).unwrap();
    let gripper = OpenGripper::new(&Gripper::franka_hand(), 0.08).unwrap();
    assert!(solid.penetrated_by(
        &gripper,
        &top_grasp(TOP_FACE_Z - 0.005),
        OPEN_GRIPPER_TOLERANCE
    ));
    assert!(!solid.penetrated_by(
        &gripper,
        &top_grasp(TOP_FACE_Z - 0.0005),
        OPEN_GRIPPER_TOLERANCE
    ));
    assert!(!solid.penetrated_by(
        &gripper,
        &top_grasp(TOP_FACE_Z + 0.005),
        OPEN_GRIPPER_TOLERANCE
    ));
    // A gripper wholly inside a large object touches no surface; it is caught too.
    let block = grasp_core::scene::SceneObject {
        name: None,
        pose: Isometry3::identity(),
        geometry: grasp_core::scene::ObjectGeometry::Box {
            half_extents: Vector3::new(0.4, 0.4, 0.4),
        },
    };
    let solid = ExactObject::new(&block).unwrap();
    assert!(solid.penetrated_by(&gripper, &Isometry3::identity(), OPEN_GRIPPER_TOLERANCE));
}
