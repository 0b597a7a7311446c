//! The hold-test protocol (see the module docs of [`super`]): place, close with a bounded force,
//! pull sequentially along the six object axes, compare the centre-of-mass displacement with
//! the threshold.

use nalgebra::{Isometry3, UnitQuaternion};
use rayon::prelude::*;

use super::convert::{iso_is_finite, vec_to};
use super::gripper_body::{open_collision, validate_gripper};
use super::world::HoldWorld;
use super::{
    FailureReason, GripperOutcome, HoldConfig, HoldObject, HoldResult, PhysicsError, PullDirection,
    PullOutcome,
};
use grasp_core::robot::Gripper;

/// A gripper at a grasp pose: the pose of the gripper frame (GraspGen convention, see
/// [`Gripper`]) in the object frame. The jaws start fully open (`max_opening`).
#[derive(Debug, Clone, Copy)]
pub struct Placement<'a> {
    /// The gripper.
    pub gripper: &'a Gripper,
    /// Gripper frame in the object frame.
    pub pose: Isometry3<f64>,
}

impl<'a> Placement<'a> {
    /// A placement of `gripper` at `pose`.
    pub fn new(gripper: &'a Gripper, pose: Isometry3<f64>) -> Self {
        Self { gripper, pose }
    }
}

/// Hold test of one single-arm grasp.
pub fn hold_test_single(
    object: &HoldObject,
    gripper: &Gripper,
    pose: &Isometry3<f64>,
    cfg: &HoldConfig,
) -> Result<HoldResult, PhysicsError> {
    hold_test(object, &[Placement::new(gripper, *pose)], cfg)
}

/// Hold test of a dual-arm grasp: both grippers hold the object at once; same pulls.
pub fn hold_test_dual(
    object: &HoldObject,
    grippers: [&Gripper; 2],
    poses: &[Isometry3<f64>; 2],
    cfg: &HoldConfig,
) -> Result<HoldResult, PhysicsError> {
    hold_test(
        object,
        &[
            Placement::new(grippers[0], poses[0]),
            Placement::new(grippers[1], poses[1]),
        ],
        cfg,
    )
}

/// Single-arm hold tests of many grasps of one object, in parallel (rayon). Each simulation is
/// independent and single-threaded, so results do not depend on the thread count.
pub fn hold_test_batch(
    object: &HoldObject,
    gripper: &Gripper,
    poses: &[Isometry3<f64>],
    cfg: &HoldConfig,
) -> Vec<Result<HoldResult, PhysicsError>> {
    poses
        .par_iter()
        .map(|p| hold_test_single(object, gripper, p, cfg))
        .collect()
}

/// Dual-arm hold tests of many grasp pairs of one object, in parallel (rayon).
pub fn hold_test_batch_dual(
    object: &HoldObject,
    grippers: [&Gripper; 2],
    pairs: &[[Isometry3<f64>; 2]],
    cfg: &HoldConfig,
) -> Vec<Result<HoldResult, PhysicsError>> {
    pairs
        .par_iter()
        .map(|p| hold_test_dual(object, grippers, p, cfg))
        .collect()
}

/// Hold test of any number (≥ 1) of grippers holding the object together.
pub fn hold_test(
    object: &HoldObject,
    placements: &[Placement<'_>],
    cfg: &HoldConfig,
) -> Result<HoldResult, PhysicsError> {
    cfg.validate()?;
    if placements.is_empty() {
        return Err(PhysicsError::NoGripper);
    }
    let mut setups = Vec::with_capacity(placements.len());
    for p in placements {
        validate_gripper(p.gripper)?;
        if !iso_is_finite(&p.pose) {
            return Err(PhysicsError::NonFinite { what: "grasp pose" });
        }
        let q = p.pose.rotation.quaternion();
        if q.norm() < 1e-9 {
            return Err(PhysicsError::NonFinite {
                what: "grasp rotation (zero quaternion)",
            });
        }
        // Re-normalise: poses read from files drift off the unit sphere.
        let pose = Isometry3::from_parts(p.pose.translation, UnitQuaternion::new_normalize(*q));
        setups.push((p.gripper, pose, p.gripper.max_opening));
    }

    let mut outcomes: Vec<GripperOutcome> = Vec::with_capacity(setups.len());
    let mut failure = None;
    for (i, (g, pose, width)) in setups.iter().enumerate() {
        let hit = open_collision(object, g, pose, *width, cfg.open_collision_tolerance)?;
        if hit && failure.is_none() {
            failure = Some(FailureReason::OpenCollision { gripper: i });
        }
        outcomes.push(GripperOutcome {
            open_collision: hit,
            closed_width: *width,
            closed_on_nothing: false,
            final_width: *width,
            pad_forces: [0.0; 2],
        });
    }
    if failure.is_some() && cfg.stop_at_first_failure {
        return Ok(HoldResult {
            success: false,
            failure,
            grippers: outcomes,
            close_displacement: 0.0,
            pulls: Vec::new(),
            steps: 0,
        });
    }

    let mut sim = HoldWorld::new(object, &setups, cfg)?;
    // The object body starts at the identity, so its centre of mass is the object's own; rapier
    // only updates the body's world centre of mass in the first step (before it, it reads 0,
    // which made every `close_displacement` the centre of mass's distance from the origin).
    let start_com = object.com();
    let mut steps = 0usize;

    // Close until every finger has been slower than the stall speed for the stall duration.
    let max_close = cfg.steps(cfg.max_close_duration);
    let stall_steps = cfg.steps(cfg.stall_duration).max(1);
    let mut slow = 0usize;
    for k in 0..max_close {
        sim.step(cfg.dt);
        steps += 1;
        let fastest = sim
            .grippers
            .iter()
            .map(|g| g.max_finger_speed(&sim.world))
            .fold(0.0, f64::max);
        // The first steps are skipped: the fingers start at rest.
        if k >= 2 && fastest < cfg.stall_speed {
            slow += 1;
            if slow >= stall_steps {
                break;
            }
        } else {
            slow = 0;
        }
    }
    for _ in 0..cfg.steps(cfg.settle_duration) {
        sim.step(cfg.dt);
        steps += 1;
    }
    for (i, g) in sim.grippers.iter().enumerate() {
        outcomes[i].closed_width = g.width(&sim.world);
        outcomes[i].closed_on_nothing = g.is_empty(&sim.world, cfg.empty_width);
        outcomes[i].pad_forces = g.pad_forces(&sim.world, cfg.dt);
        if outcomes[i].closed_on_nothing && failure.is_none() {
            failure = Some(FailureReason::EmptyJaws { gripper: i });
        }
    }
    let reference = sim.object_com();
    let close_displacement = (reference - start_com).norm();

    let mut pulls = Vec::with_capacity(6);
    if failure.is_none() || !cfg.stop_at_first_failure {
        if cfg.gravity {
            sim.world.bodies[sim.object].set_gravity_scale(1.0, true);
        }
        let pull_steps = cfg.steps(cfg.pull_duration);
        for direction in PullDirection::ALL {
            let force = vec_to(&(direction.unit() * cfg.pull_force));
            {
                let body = &mut sim.world.bodies[sim.object];
                body.reset_forces(true);
                body.add_force(force, true);
            }
            let mut max_d: f64 = 0.0;
            let mut d = 0.0;
            for _ in 0..pull_steps {
                sim.step(cfg.dt);
                steps += 1;
                d = (sim.object_com() - reference).norm();
                // A non-finite position means the simulation blew up: count it as a failure.
                if !d.is_finite() {
                    d = f64::INFINITY;
                }
                max_d = max_d.max(d);
            }
            let held = max_d <= cfg.success_threshold;
            pulls.push(PullOutcome {
                direction,
                max_displacement: max_d,
                final_displacement: d,
                held,
            });
            if !held {
                if failure.is_none() {
                    failure = Some(FailureReason::Slipped { direction });
                }
                if cfg.stop_at_first_failure {
                    break;
                }
            }
        }
    }
    for (i, g) in sim.grippers.iter().enumerate() {
        outcomes[i].final_width = g.width(&sim.world);
    }
    Ok(HoldResult {
        success: failure.is_none() && pulls.len() == 6,
        failure,
        grippers: outcomes,
        close_displacement,
        pulls,
        steps,
    })
}
