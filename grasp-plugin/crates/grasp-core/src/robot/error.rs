//! Errors for robot loading and kinematics.
//!
//! Every variant that comes from a description names its `source` (the file path, or the label
//! a caller gave to an in-memory string) and the offending link or joint, so a user editing a
//! large URDF can find the problem without a debugger.

use thiserror::Error;

/// Everything that can go wrong when loading a robot or evaluating its kinematics.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RobotError {
    /// The file could not be read.
    #[error("{source_name}: cannot read file: {message}")]
    Io {
        /// Path of the file.
        source_name: String,
        /// The operating system's message.
        message: String,
    },
    /// urdf-rs rejected the XML (malformed XML or a missing required attribute).
    #[error("{source_name}: malformed URDF: {message}")]
    Urdf {
        /// File path or caller-supplied label.
        source_name: String,
        /// urdf-rs's message.
        message: String,
    },
    /// A link named by the caller or by a joint does not exist.
    #[error("{source_name}: link '{link}' not found{}", context_suffix(.context))]
    MissingLink {
        /// File path or label.
        source_name: String,
        /// The missing link's name.
        link: String,
        /// Who referenced it (e.g. "base link", "child of joint 'j2'").
        context: String,
    },
    /// Two links or two joints share a name.
    #[error("{source_name}: duplicate {kind} name '{name}'")]
    DuplicateName {
        /// File path or label.
        source_name: String,
        /// "link" or "joint".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A link is the child of more than one joint (the URDF must be a tree).
    #[error(
        "{source_name}: link '{link}' has more than one parent joint ('{first}' and '{second}')"
    )]
    MultipleParents {
        /// File path or label.
        source_name: String,
        /// The link with several parents.
        link: String,
        /// First parent joint.
        first: String,
        /// Second parent joint.
        second: String,
    },
    /// Following parent joints from a link comes back to that link.
    #[error("{source_name}: kinematic cycle through link '{link}'")]
    Cycle {
        /// File path or label.
        source_name: String,
        /// A link on the cycle.
        link: String,
    },
    /// The tip link is not downstream of the base link.
    #[error("{source_name}: tip link '{tip}' is not downstream of base link '{base}'")]
    NotDownstream {
        /// File path or label.
        source_name: String,
        /// Requested base link.
        base: String,
        /// Requested tip link.
        tip: String,
    },
    /// The chain from base to tip has no revolute, continuous or prismatic joint.
    #[error("{source_name}: chain '{base}' → '{tip}' has no actuated joint")]
    NoActuatedJoints {
        /// File path or label.
        source_name: String,
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
    /// A joint type the serial-chain model cannot represent lies on the chain.
    #[error("{source_name}: joint '{joint}' has unsupported type {kind} on the chain")]
    UnsupportedJoint {
        /// File path or label.
        source_name: String,
        /// Joint name.
        joint: String,
        /// The URDF type (floating, planar, spherical).
        kind: String,
    },
    /// A number is NaN or infinite where a finite value is required.
    #[error("{source_name}: non-finite value in {element} ({field})")]
    NonFinite {
        /// File path or label.
        source_name: String,
        /// The element, e.g. "joint 'j1'" or "link 'l1' sphere 2".
        element: String,
        /// Which field.
        field: String,
    },
    /// A joint's lower limit exceeds its upper limit.
    #[error("{source_name}: joint '{joint}' has lower limit {lower} > upper limit {upper}")]
    InvalidLimits {
        /// File path or label.
        source_name: String,
        /// Joint name.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A moving joint's axis is (numerically) zero.
    #[error("{source_name}: joint '{joint}' has a zero-length axis")]
    ZeroAxis {
        /// File path or label.
        source_name: String,
        /// Joint name.
        joint: String,
    },
    /// A mimic joint refers to a joint that does not exist.
    #[error("{source_name}: joint '{joint}' mimics unknown joint '{driver}'")]
    UnknownMimicDriver {
        /// File path or label.
        source_name: String,
        /// The mimic joint.
        joint: String,
        /// The joint it claims to follow.
        driver: String,
    },
    /// A collision-sphere file could not be parsed or has invalid content.
    #[error("{source_name}: invalid sphere file: {message}")]
    Spheres {
        /// File path or label.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A robot description file (SRDF, mesh reference, package path, the keys of a scene's
    /// URDF robot) is unusable.
    #[error("{source_name}: {message}")]
    Description {
        /// File path or label (the SRDF, the URDF, ...).
        source_name: String,
        /// What is wrong, naming the element or value.
        message: String,
    },
    /// A joint vector has the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    DofMismatch {
        /// The chain's number of variables.
        expected: usize,
        /// The length supplied.
        got: usize,
    },
    /// A joint value or pose passed at run time is NaN or infinite.
    #[error("non-finite {what}")]
    NonFiniteInput {
        /// What was non-finite.
        what: &'static str,
    },
    /// An invalid configuration value (IK config, gripper opening, ...).
    #[error("invalid {what}: {message}")]
    InvalidConfig {
        /// The parameter.
        what: &'static str,
        /// Why it is invalid.
        message: String,
    },
}

fn context_suffix(context: &str) -> String {
    if context.is_empty() {
        String::new()
    } else {
        format!(" ({context})")
    }
}
