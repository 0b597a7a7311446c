//! Physics hold test (the paper's SR_hold metric and the dataset labeller), simulated with rapier.
//! SR_hold is the holding success rate of Sec. V-C, measured here in rapier where the paper
//! uses MuJoCo; the labels are those of the grasps the priors of Sec. III are trained on.
//!
//! May depend on `grasp-core` (the gripper, its errors, triangle meshes), rapier and rayon; never
//! on the priors, steering, rewards or evaluation, so the test cannot know how a grasp was made.
//!
//! # Protocol (paper Sec. V-C)
//! 1. The object sits at the origin of its own frame (world frame = object frame), free, with
//!    gravity off by default. Every gripper is placed at its grasp pose (a pose of the GraspGen
//!    gripper frame, see [`grasp_core::robot::Gripper`]) with its jaws fully open. There are no
//!    environment obstacles.
//! 2. The palm is a kinematic body that never moves. Each finger is a dynamic body on a prismatic
//!    joint along the closing axis, driven by a velocity motor whose force is capped at
//!    [`HoldConfig::grip_force`]: the squeeze on the object is bounded, as on a force-controlled
//!    hand. The jaws close until they stall on the object (or reach the end of the stroke).
//!    Each pad resists twisting about its contact normal up to `μ·(3π/16)·a·N`, the torsional
//!    friction of a finite contact patch of radius [`HoldConfig::pad_patch_radius`] (rigid point
//!    contacts have none).
//! 3. The object's centre of mass after closing is the reference. A 3 N force is applied at the
//!    centre of mass along `+x, −x, +y, −y, +z, −z` of the object frame, one after the other,
//!    without releasing or re-grasping in between (the paper's "applied sequentially").
//! 4. The grasp holds if no jaw closed on nothing, the open gripper did not already penetrate
//!    the object, and the centre of mass stayed within 5 cm of the reference during every pull.
//!
//! See `docs/physics.md` for the reasons behind every default and the measured outcomes of the
//! physical sanity cases.
//!
//! # Layout
//! * [`config`]: [`HoldConfig`], every number of the protocol.
//! * [`shape`]: [`HoldObject`], object shapes turned into colliders (primitives, convex hulls,
//!   convex decomposition, compounds), with mass and centre of mass.
//! * [`gripper_body`]: a [`grasp_core::robot::Gripper`] as a kinematic palm plus two motorised
//!   fingers.
//! * [`world`]: building the rapier world for one test.
//! * [`hold`]: the protocol itself, single grasps, dual-arm pairs and rayon batches.
//! * [`result`]: [`HoldResult`] and its parts.

pub mod config;
mod convert;
pub mod error;
pub mod gripper_body;
pub mod hold;
pub mod result;
pub mod shape;
pub mod world;

pub use config::{FrictionModelChoice, HoldConfig};
pub use error::PhysicsError;
pub use hold::{
    Placement, hold_test, hold_test_batch, hold_test_batch_dual, hold_test_dual, hold_test_single,
};
pub use result::{FailureReason, GripperOutcome, HoldResult, PullDirection, PullOutcome};
pub use shape::{DecompositionParams, HoldObject, MeshMode, ObjectShape};
