//! Physical sanity of the hold test: grasps whose outcome follows from statics must come out
//! that way. Each test states the mechanics it relies on.

use std::f64::consts::PI;

use grasp_core::robot::Gripper;
use grasp_physics::{
    FailureReason, HoldConfig, HoldObject, HoldResult, ObjectShape, PullDirection, hold_test_dual,
    hold_test_single,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Gripper pose approaching along +z whose finger centres (mid-length of the pads) sit 3 mm
/// beyond `p`: a 4 cm object centred at `p` then clears the palm (the Franka Hand's pads start
/// 1.9 cm before their centre) and is still covered by the 5.4 cm pads.
fn from_below_at(g: &Gripper, p: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::translation(p.x, p.y, p.z - g.finger_center_z - 0.003)
}

/// Gripper pose approaching along −z (from above), closing along x, with the fingertips at
/// height `tip_z` above (x, y).
fn from_above(g: &Gripper, x: f64, y: f64, tip_z: f64) -> Isometry3<f64> {
    // π about x: gripper X stays world x, gripper Z becomes world −z.
    Isometry3::from_parts(
        Translation3::new(x, y, tip_z + g.fingertip_depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

/// A 60 × 40 cm tray: a 5 mm floor plate plus four 1 cm thick, 4 cm high rim walls, 1 kg.
/// The x walls (grasped in the tests) are centred at x = ±0.295.
fn tray() -> HoldObject {
    let cuboid = |x: f64, y: f64, z: f64| ObjectShape::Cuboid {
        half_extents: Vector3::new(x, y, z),
    };
    let mut parts = vec![(
        Isometry3::translation(0.0, 0.0, 0.0025),
        cuboid(0.3, 0.2, 0.0025),
    )];
    for s in [1.0, -1.0] {
        parts.push((
            Isometry3::translation(s * 0.295, 0.0, 0.025),
            cuboid(0.005, 0.2, 0.02),
        ));
        parts.push((
            Isometry3::translation(0.0, s * 0.195, 0.025),
            cuboid(0.29, 0.005, 0.02),
        ));
    }
    HoldObject::new(&ObjectShape::Compound(parts), 1.0, None).unwrap()
}

fn assert_all_pulls_held(r: &HoldResult, limit: f64) {
    assert!(r.success, "{r:#?}");
    assert_eq!(r.pulls.len(), 6);
    for (p, d) in r.pulls.iter().zip(PullDirection::ALL) {
        assert_eq!(p.direction, d);
        assert!(p.held && p.max_displacement < limit, "{p:?}");
    }
}

#[test]
fn closing_on_air_fails() {
    let cfg = HoldConfig::default();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    for g in [Gripper::franka_hand(), Gripper::robotiq_2f85()] {
        // Half a metre beside the object: nothing between the fingers.
        let pose = from_below_at(&g, Vector3::new(0.5, 0.0, 0.0));
        let r = hold_test_single(&object, &g, &pose, &cfg).unwrap();
        assert!(!r.success);
        assert_eq!(r.failure, Some(FailureReason::EmptyJaws { gripper: 0 }));
        assert!(r.grippers[0].closed_on_nothing && r.any_closed_on_nothing());
        assert!(r.grippers[0].closed_width.abs() < 1e-4, "{r:?}");
        // Stopped before pulling: nothing to pull.
        assert!(r.pulls.is_empty());
    }
}

#[test]
fn box_across_opposite_faces_holds() {
    // 4 cm box, narrower than both strokes (8 and 8.5 cm). Friction capacity 2·μ·F =
    // 2 · 0.8 · 70 N = 112 N against a 3 N pull: the box must not move beyond solver compliance.
    let cfg = HoldConfig::default();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    for g in [Gripper::franka_hand(), Gripper::robotiq_2f85()] {
        let r = hold_test_single(&object, &g, &from_below_at(&g, Vector3::zeros()), &cfg).unwrap();
        assert_all_pulls_held(&r, 0.005);
        let w = r.grippers[0].closed_width;
        assert!(
            (w - 0.04).abs() < 5e-4,
            "jaws should stop on the faces, width {w}"
        );
        assert!(!r.grippers[0].closed_on_nothing && !r.grippers[0].open_collision);
    }
}

#[test]
fn off_centre_box_is_centred_by_the_mimic_and_holds() {
    // 5 mm off-centre along the closing axis: the first finger to touch pushes the free box
    // until the second arrives; the coupled fingers centre it (≈ 5 mm move while closing).
    let cfg = HoldConfig::default();
    let g = Gripper::franka_hand();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    let r = hold_test_single(
        &object,
        &g,
        &from_below_at(&g, Vector3::new(0.005, 0.0, 0.0)),
        &cfg,
    )
    .unwrap();
    assert_all_pulls_held(&r, 0.005);
    assert!((r.close_displacement - 0.005).abs() < 1e-3, "{r:?}");
}

#[test]
fn close_displacement_is_measured_from_the_objects_own_centre_of_mass() {
    // The same centred grasp on a box whose frame is 10 cm from its centre: the box does not
    // move while closing. The field used to read the centre of mass's distance from the
    // object frame's origin (here 10 cm), because rapier reports the world centre of mass only
    // after the first step.
    let cfg = HoldConfig::default();
    let g = Gripper::franka_hand();
    let offset = Isometry3::translation(0.1, 0.0, 0.0);
    let cube = ObjectShape::Cuboid {
        half_extents: Vector3::new(0.02, 0.02, 0.02),
    };
    let object = HoldObject::new(&ObjectShape::Compound(vec![(offset, cube)]), 0.2, None).unwrap();
    let r = hold_test_single(
        &object,
        &g,
        &from_below_at(&g, Vector3::new(0.1, 0.0, 0.0)),
        &cfg,
    )
    .unwrap();
    assert_all_pulls_held(&r, 0.005);
    assert!(r.close_displacement < 1e-3, "{r:?}");
}

#[test]
fn box_holds_with_gravity_on() {
    // Gravity adds 0.2 kg · 9.81 = 2 N along −z, far below the 112 N friction capacity.
    let cfg = HoldConfig {
        gravity: true,
        ..HoldConfig::default()
    };
    let g = Gripper::franka_hand();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    let r = hold_test_single(&object, &g, &from_below_at(&g, Vector3::zeros()), &cfg).unwrap();
    assert_all_pulls_held(&r, 0.005);
}

#[test]
fn sphere_touched_off_the_equator_slips_out() {
    // A 3 cm-radius sphere whose centre lies 2.6 cm beyond the fingertips: the fingertip edges
    // touch it at 60° above the equator, so each contact normal is tilted 60° from the closing
    // axis. The friction cone half-angle is atan(0.8) = 38.7° < 60°: the squeeze itself has a
    // component pushing the sphere out of the jaws that friction cannot cancel, so it squirts
    // out while the jaws close and they end on nothing.
    let cfg = HoldConfig::default();
    let g = Gripper::franka_hand();
    let r_s: f64 = 0.03;
    let d = 0.026;
    let contact_angle = (d / r_s).asin();
    assert!(contact_angle > cfg.friction.atan());
    let sphere = HoldObject::sphere(r_s, 0.1).unwrap();
    let pose = Isometry3::translation(0.0, 0.0, -d - g.fingertip_depth);
    let r = hold_test_single(&sphere, &g, &pose, &cfg).unwrap();
    assert!(!r.success, "{r:?}");
    assert!(
        matches!(
            r.failure,
            Some(FailureReason::EmptyJaws { .. } | FailureReason::Slipped { .. })
        ),
        "{r:?}"
    );
    // It slipped out while closing (the sphere moved ~2 cm along the approach axis).
    assert!(r.grippers[0].closed_on_nothing && r.close_displacement > 0.01);

    // Control: the same sphere with its equator 1 cm inside the pads (opposed normals, and the
    // sphere still clear of the palm) holds.
    let equator = Isometry3::translation(0.0, 0.0, -(g.fingertip_depth - 0.01));
    let r = hold_test_single(&sphere, &g, &equator, &cfg).unwrap();
    assert_all_pulls_held(&r, 0.005);
    assert!((r.grippers[0].closed_width - 2.0 * r_s).abs() < 5e-4);
}

#[test]
fn tray_held_by_a_pair_at_opposite_rims() {
    // Two grippers close on the two short rim walls (1 cm thick), fingertips 3 cm down the 4 cm
    // walls. Any pull is shared by two grasps 59 cm apart: forces through the COM are resisted
    // by friction (2 × 112 N) and there is no lever arm worth speaking of.
    let cfg = HoldConfig::default();
    let g = Gripper::franka_hand();
    let tray = tray();
    let poses = [
        from_above(&g, 0.295, 0.0, 0.015),
        from_above(&g, -0.295, 0.0, 0.015),
    ];
    let r = hold_test_dual(&tray, [&g, &g], &poses, &cfg).unwrap();
    assert_all_pulls_held(&r, 0.005);
    assert_eq!(r.grippers.len(), 2);
    for o in &r.grippers {
        assert!((o.closed_width - 0.01).abs() < 5e-4, "{o:?}");
    }
}

#[test]
fn tray_held_at_one_rim_depends_on_the_grip_force() {
    // One gripper on one short rim, 0.295 m from the tray's centre of mass. A 3 N pull along ±y
    // at the COM is a torque of 3 × 0.295 = 0.885 N·m about the approach axis at the grasp. The
    // fingers can resist that only by shifting their normal forces across the 2 cm wide pads:
    // at most a couple F × 0.02 m (friction on the thin wall hardly helps about this axis).
    //   F = 70 N: 1.4 N·m > 0.885 N·m → holds (the tray tilts a little; COM moves a few mm).
    //   F = 20 N: 0.4 N·m < 0.885 N·m → the tray swings out of the grip.
    // (±z pulls load the 3 cm pad height instead: 70 N × 0.03 m = 2.1 N·m.)
    // The critical force from this estimate is 44 N; the simulation switches between 30 and 40 N
    // (friction at the pad contributes a little), consistent with the estimate.
    let g = Gripper::franka_hand();
    let tray = tray();
    let pose = from_above(&g, 0.295, 0.0, 0.015);
    let lever = 0.295;
    let torque = 3.0 * lever;
    let pad_width = 2.0 * g.finger_half_extents.y;

    let strong = HoldConfig::default();
    assert!(strong.grip_force * pad_width > torque);
    let r = hold_test_single(&tray, &g, &pose, &strong).unwrap();
    assert_all_pulls_held(&r, 0.02);

    let weak = HoldConfig {
        grip_force: 20.0,
        ..HoldConfig::default()
    };
    assert!(weak.grip_force * pad_width < torque);
    let r = hold_test_single(&tray, &g, &pose, &weak).unwrap();
    assert!(!r.success, "{r:?}");
    // The ±x pulls pass through the grasp (no lever): held. The first ±y pull swings it out.
    assert!(r.pulls[0].held && r.pulls[1].held, "{r:?}");
    assert_eq!(
        r.failure,
        Some(FailureReason::Slipped {
            direction: PullDirection::PosY
        })
    );
}
