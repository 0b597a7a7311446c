//! Errors of the hold test. Bad user input (poses, masses, grippers, configs) ends up here
//! instead of in a panic.

use grasp_core::robot::RobotError;

/// Why a hold test could not be run.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// A pose, dimension or number is NaN or infinite.
    #[error("non-finite {what}")]
    NonFinite {
        /// What was non-finite.
        what: &'static str,
    },
    /// A configuration value is out of range.
    #[error("invalid hold config `{field}`: {message}")]
    InvalidConfig {
        /// The offending field of [`super::HoldConfig`].
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The object description is unusable (non-positive mass, empty mesh, degenerate hull...).
    #[error("invalid object: {0}")]
    InvalidObject(String),
    /// The gripper description is unusable (opening range, box sizes).
    #[error("invalid gripper `{name}`: {message}")]
    InvalidGripper {
        /// The gripper's name.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A gripper query failed (e.g. an opening width outside the stroke).
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// No gripper was given.
    #[error("a hold test needs at least one gripper placement")]
    NoGripper,
}
