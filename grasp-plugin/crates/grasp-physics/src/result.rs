//! [`HoldResult`]: the outcome of one hold test.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// One of the six pull directions, along the object frame's axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PullDirection {
    /// `+x`.
    PosX,
    /// `−x`.
    NegX,
    /// `+y`.
    PosY,
    /// `−y`.
    NegY,
    /// `+z`.
    PosZ,
    /// `−z`.
    NegZ,
}

impl PullDirection {
    /// The six directions in the order they are applied: `+x, −x, +y, −y, +z, −z`.
    pub const ALL: [PullDirection; 6] = [
        PullDirection::PosX,
        PullDirection::NegX,
        PullDirection::PosY,
        PullDirection::NegY,
        PullDirection::PosZ,
        PullDirection::NegZ,
    ];

    /// Unit vector in the object frame.
    pub fn unit(self) -> Vector3<f64> {
        match self {
            PullDirection::PosX => Vector3::x(),
            PullDirection::NegX => -Vector3::x(),
            PullDirection::PosY => Vector3::y(),
            PullDirection::NegY => -Vector3::y(),
            PullDirection::PosZ => Vector3::z(),
            PullDirection::NegZ => -Vector3::z(),
        }
    }
}

/// What happened during one pull.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PullOutcome {
    /// Pull direction.
    pub direction: PullDirection,
    /// Largest distance of the centre of mass from the reference during the pull (m).
    pub max_displacement: f64,
    /// Distance at the end of the pull (m).
    pub final_displacement: f64,
    /// `max_displacement` stayed within the success threshold.
    pub held: bool,
}

/// Per-gripper outcome of the closing phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GripperOutcome {
    /// The open gripper already penetrated the object (beyond the tolerance).
    pub open_collision: bool,
    /// Opening width after closing and settling (m).
    pub closed_width: f64,
    /// The jaws closed on nothing (width at the minimum opening).
    pub closed_on_nothing: bool,
    /// Opening width at the end of the test (m).
    pub final_width: f64,
    /// Net contact force on each pad (left, right) at the end of settling (N): the squeeze the
    /// pulls start from (≈ the grip force when both pads touch). Absent in old records: 0.
    #[serde(default)]
    pub pad_forces: [f64; 2],
}

/// Why a grasp failed (the first reason found, in protocol order).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum FailureReason {
    /// Gripper `gripper` penetrates the object at its open pose, so the grasp is not executable.
    OpenCollision {
        /// Index of the gripper.
        gripper: usize,
    },
    /// Gripper `gripper`'s jaws closed on nothing.
    EmptyJaws {
        /// Index of the gripper.
        gripper: usize,
    },
    /// The centre of mass left the threshold ball during this pull.
    Slipped {
        /// The pull that moved it.
        direction: PullDirection,
    },
}

/// Outcome of a hold test. Deterministic for the same inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HoldResult {
    /// The grasp holds: no open collision, no empty jaws, all six pulls held.
    pub success: bool,
    /// The first failure, if any.
    pub failure: Option<FailureReason>,
    /// One entry per gripper, in the order given.
    pub grippers: Vec<GripperOutcome>,
    /// Distance the centre of mass moved while the jaws closed (m); not part of the criterion
    /// (the reference is taken after closing) but useful to spot grasps that shove the object.
    pub close_displacement: f64,
    /// The pulls that were run, in order; fewer than six if the test stopped at a failure.
    pub pulls: Vec<PullOutcome>,
    /// Simulated steps (cost indicator).
    pub steps: usize,
}

impl HoldResult {
    /// Largest displacement for `direction`, if that pull was run.
    pub fn max_displacement(&self, direction: PullDirection) -> Option<f64> {
        self.pulls
            .iter()
            .find(|p| p.direction == direction)
            .map(|p| p.max_displacement)
    }

    /// Whether any gripper closed on nothing.
    pub fn any_closed_on_nothing(&self) -> bool {
        self.grippers.iter().any(|g| g.closed_on_nothing)
    }
}
