//! Everything that can stop a steering run, each variant naming the value or field at fault.

use std::path::PathBuf;

use grasp_core::reward::RewardError;
use grasp_core::scene::SceneError;
use grasp_priors::PriorError;

/// Why a run could not start, or its output could not be written.
///
/// A run that starts always finishes with `N` grasps (fewer only for [`super::Method::Rejection`]):
/// infeasible scenes give honest verdicts and a warning in the output, not an error.
#[derive(Debug, thiserror::Error)]
pub enum SteerError {
    /// A configuration value is out of range.
    #[error("steer config: {field} must be {expected}, got {value}")]
    Config {
        /// Dotted field path, e.g. `tau` or `reward.scales.env`.
        field: String,
        /// What was required.
        expected: String,
        /// What was there (formatted).
        value: String,
    },
    /// A configuration file is not valid TOML, or has an unknown key or a wrong type.
    #[error("{}: {message}", path.display())]
    ConfigSyntax {
        /// The file (or `<memory>`).
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The object cloud has a NaN or infinite coordinate.
    #[error("object cloud: point {index} is not finite: {value:?}")]
    CloudNonFinite {
        /// Index of the first bad point.
        index: usize,
        /// Its coordinates.
        value: [f64; 3],
    },
    /// The object cloud has too few points to describe an object.
    #[error("object cloud: {points} point(s) is too few, at least {min} are needed")]
    CloudTooSmall {
        /// Points given.
        points: usize,
        /// The minimum.
        min: usize,
    },
    /// The scene is unusable for this arm setting (wrong robot count, unknown builtin, bad file).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The reward evaluator could not be built (placements, robot models, reward config).
    #[error(transparent)]
    Reward(#[from] RewardError),
    /// A prior or discriminator could not be loaded or conditioned (wrong weight file, …).
    #[error(transparent)]
    Prior(#[from] PriorError),
    /// A user's prior ([`super::custom`]) has an unusable schedule or κ, or gave an unusable
    /// output during the run (an error, a panic, the wrong number of rows, a NaN or infinity).
    #[error("custom prior `{name}`: {message}")]
    CustomPrior {
        /// The model's name.
        name: String,
        /// What was wrong, with the level and row.
        message: String,
    },
    /// The SMC engine refused its configuration.
    #[error("smc engine: {0}")]
    Smc(#[from] smc_core::SmcError),
    /// The local refinement could not be set up (bad `refine` settings, or its per-arm
    /// screening evaluators).
    #[error(transparent)]
    Refine(#[from] super::refine::RefineError),
    /// The gradient guidance could not be set up (bad `guidance` settings, or its per-arm
    /// evaluators).
    #[error(transparent)]
    Guidance(#[from] super::guidance::GuidanceError),
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system reported.
        message: String,
    },
}

impl SteerError {
    /// A [`SteerError::Config`] for `field`.
    pub fn config(
        field: impl Into<String>,
        expected: impl Into<String>,
        value: impl std::fmt::Display,
    ) -> Self {
        SteerError::Config {
            field: field.into(),
            expected: expected.into(),
            value: value.to_string(),
        }
    }
}
