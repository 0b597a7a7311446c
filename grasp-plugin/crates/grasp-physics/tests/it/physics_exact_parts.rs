//! Hold bodies built from a procedural object's exact convex parts
//! (`HoldObject::from_object`) against the generic VHACD decomposition (`MeshMode::Auto`): a
//! 4 mm bowl wall grasped from above, where VHACD fattens the wall and the exact parts do not.

use std::f64::consts::PI;
use std::time::Instant;

use grasp_core::object::{BowlParams, MugParams, Object, ObjectSpec};
use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, HoldResult, MeshMode, hold_test_single};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A 12 cm bowl, 6 cm deep, 4 mm wall; fine facets so that the wall under the pads is nearly
/// flat (the chord sag over the 2 cm pad is then ≈ 0.3 mm).
fn thin_bowl() -> Object {
    let spec = ObjectSpec::Bowl(BowlParams {
        radius: 0.12,
        depth: 0.06,
        wall_thickness: 0.004,
        segments: 96,
        rings: 32,
    });
    Object::from_spec(&spec, 500.0).unwrap()
}

/// Gripper pointing down (+Z approach onto −z), closing along x, jaws straddling the rim at
/// angle 0 (mid-wall x = radius − t/2) with the fingertips `below_rim` under the rim.
fn rim_grasp(g: &Gripper, radius: f64, t: f64, rim_z: f64, below_rim: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(radius - 0.5 * t, 0.0, rim_z - below_rim + g.fingertip_depth),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

fn timed(body: &HoldObject, g: &Gripper, pose: &Isometry3<f64>) -> (HoldResult, f64) {
    let cfg = HoldConfig {
        stop_at_first_failure: false,
        ..HoldConfig::default()
    };
    let t = Instant::now();
    let r = hold_test_single(body, g, pose, &cfg).unwrap();
    (r, t.elapsed().as_secs_f64())
}

#[test]
fn a_thin_bowl_wall_is_gripped_at_its_true_thickness_with_exact_parts() {
    let bowl = thin_bowl();
    let (mass, com) = (bowl.mass(), Some(bowl.center_of_mass()));
    let t = Instant::now();
    let exact = HoldObject::from_object(&bowl, mass, com).unwrap();
    let prep_exact = t.elapsed();
    let t = Instant::now();
    let auto = HoldObject::from_mesh(bowl.mesh(), MeshMode::Auto, mass, com).unwrap();
    let prep_auto = t.elapsed();
    // The exact parts tile the mesh: same volume (VHACD's parts do not).
    assert!((exact.volume() - bowl.volume()).abs() < 1e-9 * bowl.volume());
    assert_eq!(exact.num_parts(), bowl.convex_parts().unwrap().len());

    let g = Gripper::franka_hand();
    let pose = rim_grasp(&g, 0.12, 0.004, 0.06, 0.003);
    let (r_exact, s_exact) = timed(&exact, &g, &pose);
    let (r_auto, s_auto) = timed(&auto, &g, &pose);
    let (w_exact, w_auto) = (
        r_exact.grippers[0].closed_width,
        r_auto.grippers[0].closed_width,
    );
    eprintln!(
        "4 mm bowl wall: exact {} parts (prepared in {prep_exact:?}) closed {:.2} mm, {:?} \
         in {s_exact:.2} s; VHACD {} parts ({prep_auto:?}) closed {:.2} mm, {:?} in {s_auto:.2} s",
        exact.num_parts(),
        1e3 * w_exact,
        r_exact.failure,
        auto.num_parts(),
        1e3 * w_auto,
        r_auto.failure,
    );
    assert!(!r_exact.grippers[0].open_collision && !r_exact.grippers[0].closed_on_nothing);
    assert!((w_exact - 0.004).abs() < 1e-3, "{r_exact:?}");
    assert!(w_auto > w_exact + 1e-3, "VHACD {w_auto} vs exact {w_exact}");

    // The same bowl at the datasets' resolution (48 segments, 16 rings: 768 parts), for the
    // cost per grasp (printed, not pinned).
    let spec = ObjectSpec::Bowl(BowlParams {
        radius: 0.12,
        depth: 0.06,
        wall_thickness: 0.004,
        segments: 48,
        rings: 16,
    });
    let coarse = Object::from_spec(&spec, 500.0).unwrap();
    let (mass, com) = (coarse.mass(), Some(coarse.center_of_mass()));
    let exact = HoldObject::from_object(&coarse, mass, com).unwrap();
    let auto = HoldObject::from_mesh(coarse.mesh(), MeshMode::Auto, mass, com).unwrap();
    let (r_exact, s_exact) = timed(&exact, &g, &pose);
    let (r_auto, s_auto) = timed(&auto, &g, &pose);
    eprintln!(
        "48 x 16 bowl: exact {} parts closed {:.2} mm, {:?} in {s_exact:.2} s; VHACD {} parts \
         closed {:.2} mm, {:?} in {s_auto:.2} s",
        exact.num_parts(),
        1e3 * r_exact.grippers[0].closed_width,
        r_exact.failure,
        auto.num_parts(),
        1e3 * r_auto.grippers[0].closed_width,
        r_auto.failure,
    );
}

#[test]
fn a_mug_wall_grasp_runs_on_exact_parts_and_on_vhacd() {
    // Timing figures (printed) for a mug with exact parts vs VHACD; the verdicts are not
    // pinned here, only that both bodies simulate and the exact jaws close at the wall.
    let spec = ObjectSpec::Mug(MugParams {
        radius: 0.045,
        height: 0.1,
        wall_thickness: 0.004,
        bottom_thickness: 0.006,
        handle_height: 0.07,
        handle_reach: 0.03,
        handle_width: 0.01,
        handle_thickness: 0.012,
        segments: 48,
    });
    let mug = Object::from_spec(&spec, 500.0).unwrap();
    let (mass, com) = (mug.mass(), Some(mug.center_of_mass()));
    let exact = HoldObject::from_object(&mug, mass, com).unwrap();
    let auto = HoldObject::from_mesh(mug.mesh(), MeshMode::Auto, mass, com).unwrap();
    let g = Gripper::franka_hand();
    // Across the wall opposite the handle (angle π): rotate the rim grasp by π about z.
    let pose = Isometry3::rotation(Vector3::z() * PI) * rim_grasp(&g, 0.045, 0.004, 0.1, 0.005);
    let (r_exact, s_exact) = timed(&exact, &g, &pose);
    let (r_auto, s_auto) = timed(&auto, &g, &pose);
    eprintln!(
        "mug wall: exact {} parts closed {:.2} mm, held {} in {s_exact:.2} s; VHACD {} parts \
         closed {:.2} mm, held {} in {s_auto:.2} s",
        exact.num_parts(),
        1e3 * r_exact.grippers[0].closed_width,
        r_exact.success,
        auto.num_parts(),
        1e3 * r_auto.grippers[0].closed_width,
        r_auto.success,
    );
    // The jaws stop on the wall: 4 mm, plus 0.7 mm for the 48-gon's chord under the 2.1 cm pad,
    // plus the tilt of the light mug pushed while closing.
    let w_exact = r_exact.grippers[0].closed_width;
    assert!((w_exact - 0.004).abs() < 1.5e-3, "{r_exact:?}");
    assert!(
        r_auto.grippers[0].closed_width > w_exact + 1e-3,
        "{r_auto:?}"
    );
}
