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
/// never sees a half-written table ([`grasp_core::io::atomic::write_atomic`]: a symbolic link
/// or a non-regular file at `path` is refused, not replaced).
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<(), EvalError> {
    grasp_core::io::atomic::write_atomic(path, bytes).map_err(|e| EvalError::Io {
        path: path.to_path_buf(),
        message: e.reason(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_refuses_a_directory_and_names_it() {
        let dir = std::env::temp_dir().join(format!("s2g_eval_atomic_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("table.md")).unwrap();
        let e = write_atomic(&dir.join("table.md"), b"x").unwrap_err();
        assert!(matches!(e, EvalError::Io { .. }), "{e:?}");
        let text = e.to_string();
        assert!(
            text.contains("table.md") && text.contains("a directory, not a regular file"),
            "{text}"
        );
        write_atomic(&dir.join("ok.md"), b"| a |\n").unwrap();
        assert_eq!(std::fs::read(dir.join("ok.md")).unwrap(), b"| a |\n");
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["ok.md", "table.md"]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
