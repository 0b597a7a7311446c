//! Errors of the learned priors.

use std::path::PathBuf;

/// Everything that can go wrong when building, loading or training a prior.
///
/// Every file-related variant names the file, so a user who pointed the tool at the wrong
/// checkpoint sees which one.
#[derive(Debug, thiserror::Error)]
pub enum PriorError {
    /// An object point cloud was empty or held non-finite coordinates.
    #[error("invalid point cloud: {0}")]
    InvalidCloud(String),
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The data set cannot feed training (no objects, no grasps, …).
    #[error("invalid data set: {0}")]
    InvalidDataset(String),
    /// A file could not be read or written.
    #[error("cannot access {path}: {message}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the operating system or the decoder reported.
        message: String,
    },
    /// A weight file does not fit the model it is loaded into (other architecture, other prior,
    /// or a corrupt file).
    #[error("weight file {path} does not match the {expected} model: {message}")]
    Mismatch {
        /// The weight file.
        path: PathBuf,
        /// The model kind the caller tried to load.
        expected: String,
        /// Why it does not fit.
        message: String,
    },
    /// A tensor could not be read back from the backend.
    #[error("tensor read-back failed: {0}")]
    Tensor(String),
}
