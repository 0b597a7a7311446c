//! Hold-test inputs: bad input gives errors (never panics), results are deterministic and the
//! parallel batch matches the sequential runs, configs and results round-trip through serde.

use grasp_core::robot::Gripper;
use grasp_physics::{
    FailureReason, HoldConfig, HoldObject, HoldResult, PhysicsError, Placement, hold_test,
    hold_test_batch, hold_test_batch_dual, hold_test_single,
};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

fn cube() -> HoldObject {
    HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap()
}

fn centred(g: &Gripper) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, -g.finger_center_z)
}

#[test]
fn same_inputs_same_result() {
    let g = Gripper::franka_hand();
    let cfg = HoldConfig::default();
    let pose = Isometry3::from_parts(
        Translation3::new(0.003, -0.002, -g.finger_center_z + 0.004),
        UnitQuaternion::from_euler_angles(0.05, -0.03, 0.2),
    );
    let a = hold_test_single(&cube(), &g, &pose, &cfg).unwrap();
    let b = hold_test_single(&cube(), &g, &pose, &cfg).unwrap();
    assert_eq!(a, b);
}

#[test]
fn parallel_batch_matches_sequential_runs() {
    let g = Gripper::franka_hand();
    let cfg = HoldConfig::default();
    let object = cube();
    let poses: Vec<Isometry3<f64>> = (0..6)
        .map(|i| {
            let t = i as f64;
            Isometry3::from_parts(
                Translation3::new(0.002 * t - 0.005, 0.001 * t, -g.finger_center_z),
                UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3 * t),
            )
        })
        .chain([Isometry3::translation(1.0, 0.0, 0.0)])
        .collect();
    let batch = hold_test_batch(&object, &g, &poses, &cfg);
    assert_eq!(batch.len(), poses.len());
    for (p, r) in poses.iter().zip(&batch) {
        let seq = hold_test_single(&object, &g, p, &cfg).unwrap();
        assert_eq!(r.as_ref().unwrap(), &seq);
    }
    assert!(batch[..6].iter().all(|r| r.as_ref().unwrap().success));
    assert!(!batch[6].as_ref().unwrap().success);

    let pairs = [[centred(&g), Isometry3::translation(1.0, 0.0, 0.0)]];
    let dual = hold_test_batch_dual(&object, [&g, &g], &pairs, &cfg);
    // The second gripper closes on air: the pair fails and says which gripper.
    assert_eq!(
        dual[0].as_ref().unwrap().failure,
        Some(FailureReason::EmptyJaws { gripper: 1 })
    );
}

#[test]
fn nan_pose_is_an_error() {
    let g = Gripper::franka_hand();
    let cfg = HoldConfig::default();
    let object = cube();
    let mut pose = centred(&g);
    pose.translation.vector.x = f64::NAN;
    assert!(matches!(
        hold_test_single(&object, &g, &pose, &cfg),
        Err(PhysicsError::NonFinite { .. })
    ));
    let bad_rot = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0)),
    );
    assert!(matches!(
        hold_test_single(&object, &g, &bad_rot, &cfg),
        Err(PhysicsError::NonFinite { .. })
    ));
    // In a batch the bad pose errors alone.
    let out = hold_test_batch(&object, &g, &[centred(&g), pose], &cfg);
    assert!(out[0].is_ok() && out[1].is_err());
}

#[test]
fn non_positive_or_nan_mass_is_an_error() {
    for m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), m).unwrap_err();
        assert!(matches!(e, PhysicsError::InvalidObject(_)), "{m}: {e}");
        assert!(e.to_string().contains("mass"));
    }
    assert!(HoldObject::sphere(-0.01, 1.0).is_err());
    assert!(HoldObject::cylinder(0.05, f64::NAN, 1.0).is_err());
    assert!(
        HoldObject::new(
            &grasp_physics::ObjectShape::Sphere { radius: 0.02 },
            1.0,
            Some(Point3::new(f64::NAN, 0.0, 0.0))
        )
        .is_err()
    );
}

#[test]
fn impossible_grippers_are_errors() {
    let cfg = HoldConfig::default();
    let object = cube();
    // Opening range inverted: the smallest opening is wider than the stroke.
    let mut g = Gripper::franka_hand();
    g.min_opening = 0.1;
    let e = hold_test_single(&object, &g, &centred(&g), &cfg).unwrap_err();
    assert!(matches!(e, PhysicsError::InvalidGripper { .. }), "{e}");
    // Stroke in millimetres by mistake.
    let mut g = Gripper::franka_hand();
    g.max_opening = 80.0;
    assert!(hold_test_single(&object, &g, &centred(&g), &cfg).is_err());
    // Zero-thickness fingers.
    let mut g = Gripper::franka_hand();
    g.finger_half_extents.x = 0.0;
    assert!(hold_test_single(&object, &g, &centred(&g), &cfg).is_err());
    let mut g = Gripper::franka_hand();
    g.finger_center_z = f64::INFINITY;
    assert!(matches!(
        hold_test_single(&object, &g, &centred(&g), &cfg),
        Err(PhysicsError::NonFinite { .. })
    ));
    assert!(matches!(
        hold_test(&object, &[], &cfg),
        Err(PhysicsError::NoGripper)
    ));
}

#[test]
fn invalid_configs_are_errors() {
    let g = Gripper::franka_hand();
    let object = cube();
    let bad = [
        HoldConfig {
            dt: 0.0,
            ..HoldConfig::default()
        },
        HoldConfig {
            friction: -0.1,
            ..HoldConfig::default()
        },
        HoldConfig {
            grip_force: f64::NAN,
            ..HoldConfig::default()
        },
        HoldConfig {
            solver_iterations: 0,
            ..HoldConfig::default()
        },
        HoldConfig {
            settle_duration: -1.0,
            ..HoldConfig::default()
        },
        HoldConfig {
            dt: 1e-9,
            ..HoldConfig::default()
        },
        HoldConfig {
            pad_patch_radius: -0.001,
            ..HoldConfig::default()
        },
        HoldConfig {
            pad_patch_radius: f64::NAN,
            ..HoldConfig::default()
        },
        HoldConfig {
            pad_patch_radius: 0.05,
            ..HoldConfig::default()
        },
    ];
    for cfg in bad {
        let e = hold_test_single(&object, &g, &centred(&g), &cfg).unwrap_err();
        assert!(matches!(e, PhysicsError::InvalidConfig { .. }), "{e}");
    }
}

#[test]
fn open_gripper_inside_the_object_fails_without_simulating() {
    // The left finger's box starts inside the cube: not an executable grasp.
    let g = Gripper::franka_hand();
    let cfg = HoldConfig::default();
    let pose = Isometry3::translation(-0.04, 0.0, -g.finger_center_z);
    let r = hold_test_single(&cube(), &g, &pose, &cfg).unwrap();
    assert_eq!(r.failure, Some(FailureReason::OpenCollision { gripper: 0 }));
    assert!(r.grippers[0].open_collision && r.steps == 0 && !r.success);
}

#[test]
fn run_all_pulls_when_asked() {
    let g = Gripper::franka_hand();
    let cfg = HoldConfig {
        stop_at_first_failure: false,
        ..HoldConfig::default()
    };
    let r = hold_test(
        &cube(),
        &[Placement::new(&g, Isometry3::translation(1.0, 0.0, 0.0))],
        &cfg,
    )
    .unwrap();
    assert_eq!(r.pulls.len(), 6);
    assert!(!r.success && r.any_closed_on_nothing());
}

#[test]
fn config_and_result_round_trip_through_serde() {
    let cfg: HoldConfig = toml::from_str("grip_force = 40.0\ngravity = true\n").unwrap();
    assert_eq!(cfg.grip_force, 40.0);
    assert!(cfg.gravity);
    assert_eq!(cfg.pull_force, HoldConfig::default().pull_force);
    assert!(toml::from_str::<HoldConfig>("grip_forse = 40.0").is_err());
    let json = serde_json::to_string(&HoldConfig::default()).unwrap();
    assert_eq!(
        serde_json::from_str::<HoldConfig>(&json).unwrap(),
        HoldConfig::default()
    );

    let g = Gripper::franka_hand();
    let r = hold_test_single(&cube(), &g, &centred(&g), &HoldConfig::default()).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: HoldResult = serde_json::from_str(&json).unwrap();
    // serde_json's float parsing may differ in the last ulp; the structure must survive exactly.
    assert!((back.grippers[0].closed_width - r.grippers[0].closed_width).abs() < 1e-15);
    assert_eq!(back.failure, r.failure);
    assert_eq!(back.success, r.success);
    assert_eq!(back.pulls.len(), r.pulls.len());
}
