//! Torsional friction of the finger pads (`HoldConfig::pad_patch_radius`): a twist about the
//! contact normal is resisted up to `τ_max = μ·(3π/16)·a·N` per pad, and not at all without it.
//!
//! The probe object is a sphere held at its equator: each pad touches it in a single point, so
//! rigid contacts give no resistance to a spin about the closing axis (the line through both
//! contacts), and any resistance measured is the patch model's. Its centre of mass is placed
//! `LEVER` above the sphere's centre (inertia taken about it), so the ±y pulls at the centre of
//! mass are a torque `F·LEVER` about the closing axis; the ±x pulls twist about y, which the
//! two contacts resist by opposite tangential friction (capacity `μ·N·2r` ≫ `F·LEVER`), and the
//! ±z pulls act along a line through both contacts' axis (no torque).

use grasp_core::robot::Gripper;
use grasp_physics::config::HERTZ_TORSION_LEVER;
use grasp_physics::{
    FailureReason, HoldConfig, HoldObject, HoldResult, ObjectShape, PullDirection, hold_test_single,
};
use nalgebra::{Isometry3, Point3, Vector3};

const RADIUS: f64 = 0.02;
const LEVER: f64 = 0.05;

/// The 2 cm sphere, 0.2 kg, centre of mass `LEVER` above its centre along the approach axis.
fn lever_sphere() -> HoldObject {
    HoldObject::new(
        &ObjectShape::Sphere { radius: RADIUS },
        0.2,
        Some(Point3::new(0.0, 0.0, LEVER)),
    )
    .unwrap()
}

/// Franka Hand from below, closing along x, the pads' mid-length at the sphere's equator.
fn grasp(g: &Gripper) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, -g.finger_center_z)
}

fn run(cfg: &HoldConfig) -> HoldResult {
    let g = Gripper::franka_hand();
    let cfg = HoldConfig {
        stop_at_first_failure: false,
        ..cfg.clone()
    };
    hold_test_single(&lever_sphere(), &g, &grasp(&g), &cfg).unwrap()
}

fn pull(r: &HoldResult, d: PullDirection) -> f64 {
    r.pulls
        .iter()
        .find(|p| p.direction == d)
        .unwrap()
        .max_displacement
}

#[test]
fn torsion_coefficient_is_the_hertz_lever() {
    let cfg = HoldConfig::default();
    // (3π/16)·a for Hertzian pressure on a disc: between the ring (a) and the uniform disc (2a/3)
    // orderings, below both: 0.589 a.
    assert!((HERTZ_TORSION_LEVER - 0.589).abs() < 1e-3);
    let expected = 0.8 * HERTZ_TORSION_LEVER * 0.005;
    assert!((cfg.torsional_friction() - expected).abs() < 1e-15);
    let off = HoldConfig {
        pad_patch_radius: 0.0,
        ..HoldConfig::default()
    };
    assert_eq!(off.torsional_friction(), 0.0);
    assert!(off.validate().is_ok());
}

#[test]
fn pad_forces_are_the_grip_force() {
    // Both pads squeeze a 4 cm box with the motor cap: 70 N each (the mimic moves a little).
    let cfg = HoldConfig::default();
    let g = Gripper::franka_hand();
    let object = HoldObject::cuboid(Vector3::new(0.02, 0.02, 0.02), 0.2).unwrap();
    let r = hold_test_single(&object, &g, &grasp(&g), &cfg).unwrap();
    assert!(r.success, "{r:?}");
    for f in r.grippers[0].pad_forces {
        assert!((f - cfg.grip_force).abs() < 0.05 * cfg.grip_force, "{r:?}");
    }
}

#[test]
fn twist_about_the_closing_axis_slips_without_torsion_and_holds_with_it() {
    // 3 N × 5 cm = 0.15 N·m about the closing axis; two default pads resist up to
    // 2 × 0.8 × 0.589 × 5 mm × 70 N = 0.33 N·m.
    let with = HoldConfig::default();
    let torque = with.pull_force * LEVER;
    assert!(torque < 2.0 * with.torsional_friction() * with.grip_force);
    let r = run(&with);
    assert!(r.success, "{r:#?}");
    for p in &r.pulls {
        assert!(p.max_displacement < 0.003, "{p:?}");
    }

    // Point contacts: nothing resists the spin, the centre of mass swings round the contact line.
    let without = HoldConfig {
        pad_patch_radius: 0.0,
        ..HoldConfig::default()
    };
    let r = run(&without);
    assert!(!r.success, "{r:#?}");
    assert_eq!(
        r.failure,
        Some(FailureReason::Slipped {
            direction: PullDirection::PosY
        }),
        "{r:#?}"
    );
    // The pulls without a torque about the closing axis still hold.
    for d in [PullDirection::PosX, PullDirection::NegX] {
        assert!(pull(&r, d) < 0.003, "{r:#?}");
    }
}

#[test]
fn twist_slip_threshold_matches_the_patch_bound() {
    // The critical pull is F* = 2·τ_max/LEVER with τ_max = μ·(3π/16)·a·N and N the measured pad
    // force (≈ 70 N; 0.33 N·m / 0.05 m = 6.6 N). Tolerance: the pads' normal forces vary by the
    // mimic's share of the pulls (±F/2 of 70 N, < 5 %) and the twist motor is 0.4 % soft, so
    // 0.9 F* must hold still and 1.1 F* must start to spin (the centre of mass then moves by
    // centimetres, though the 5 cm criterion may still pass since the spin stops once
    // F·LEVER·cos θ falls below the cap). "Still" is relative to the ±x pulls before: the mimic
    // is a spring (≈ 2 mm per 3 N), so every pull of F moves the centre of mass by ≈ F·0.7 mm/N
    // whatever holds it; a twist adds to that.
    let base = HoldConfig::default();
    let probe = run(&base);
    let n: f64 = probe.grippers[0].pad_forces.iter().sum();
    assert!(
        (n - 2.0 * base.grip_force).abs() < 0.05 * 2.0 * base.grip_force,
        "{probe:?}"
    );
    let critical = base.torsional_friction() * n / LEVER;
    assert!((critical - 6.6).abs() < 0.5, "{critical}");

    let below = run(&HoldConfig {
        pull_force: 0.9 * critical,
        ..base.clone()
    });
    let spring = pull(&below, PullDirection::PosX);
    assert!(spring < 0.006, "{below:#?}");
    assert!(
        pull(&below, PullDirection::PosY) < spring + 0.001,
        "{below:#?}"
    );
    assert!(
        pull(&below, PullDirection::NegY) < spring + 0.001,
        "{below:#?}"
    );

    let above = run(&HoldConfig {
        pull_force: 1.1 * critical,
        ..base.clone()
    });
    assert!(
        pull(&above, PullDirection::PosY) > pull(&above, PullDirection::PosX) + 0.01,
        "{above:#?}"
    );

    // A larger patch raises the threshold in proportion: 2a holds 1.1 F*.
    let wide = run(&HoldConfig {
        pull_force: 1.1 * critical,
        pad_patch_radius: 2.0 * base.pad_patch_radius,
        ..base.clone()
    });
    assert!(
        pull(&wide, PullDirection::PosY) < pull(&wide, PullDirection::PosX) + 0.001,
        "{wide:#?}"
    );
}
