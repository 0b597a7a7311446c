//! The error type of the evaluation suite.

use std::path::PathBuf;

/// Everything that can go wrong in an evaluation run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Bad input (a non-finite score, a bad shard spec, an unknown method); the message names it.
    #[error("{0}")]
    Input(String),
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A results file has a line that is not a valid record.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Scene generation failed.
    #[error("scene generation: {0}")]
    Scene(String),
}

/// Wraps an I/O error with its path.
pub(crate) fn io_err(path: &std::path::Path) -> impl Fn(std::io::Error) -> EvalError + '_ {
    move |e| EvalError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` atomically: a sibling temporary file, then a rename, so a reader
/// never sees a half-written table.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), EvalError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}
