//! The one atomic file writer every crate of the plugin writes its outputs through (run records,
//! tables, manifests, dataset files, pictures).
//!
//! [`write_atomic`] writes into a temporary sibling of the target (same directory, a name unique
//! to the process and the call), flushes it to disk, and renames it over the target, so a reader
//! sees either the old file or the whole new one, never half of it. It only ever replaces a
//! regular file or creates a new one: a target that is a directory, a device (`/dev/full`), a
//! socket or a FIFO is refused, and so is a symbolic link (replacing the link with a file would
//! silently break it; write to the link's target explicitly instead). A missing or unwritable
//! directory is a clear error that names it.
//!
//! [`write_atomic_with`] is the same for writers that want a path rather than bytes (an image
//! encoder): the caller picks the temporary's suffix, for encoders that choose the format from
//! the extension.
//!
//! ```no_run
//! use grasp_core::io::atomic::write_atomic;
//! write_atomic(std::path::Path::new("out/table.md"), b"| a | b |\n").unwrap();
//! ```

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an atomic write was refused or failed. Its `Display` starts with the target path;
/// [`AtomicWriteError::reason`] is the same text without it, for callers whose own error type
/// adds the path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AtomicWriteError {
    /// The path has no file name (it ends in `..` or is a root).
    NotAFilePath {
        /// The target.
        path: PathBuf,
    },
    /// The target is a symbolic link; it is left as it is.
    Symlink {
        /// The target.
        path: PathBuf,
        /// Where the link points.
        link_target: PathBuf,
    },
    /// The target exists and is not a regular file (a directory, a device, a socket, a FIFO).
    NotRegular {
        /// The target.
        path: PathBuf,
        /// What it is, with its article (`a directory`).
        what: &'static str,
    },
    /// The target's directory does not exist.
    MissingDirectory {
        /// The target.
        path: PathBuf,
        /// The directory.
        dir: PathBuf,
    },
    /// The target's "directory" exists but is not a directory.
    NotADirectory {
        /// The target.
        path: PathBuf,
        /// The would-be directory.
        dir: PathBuf,
    },
    /// No file can be created in the target's directory (permissions, a read-only file system).
    NotWritable {
        /// The target.
        path: PathBuf,
        /// The directory.
        dir: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// Writing, flushing or renaming failed.
    Io {
        /// The target.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl AtomicWriteError {
    /// The target path.
    pub fn path(&self) -> &Path {
        match self {
            AtomicWriteError::NotAFilePath { path }
            | AtomicWriteError::Symlink { path, .. }
            | AtomicWriteError::NotRegular { path, .. }
            | AtomicWriteError::MissingDirectory { path, .. }
            | AtomicWriteError::NotADirectory { path, .. }
            | AtomicWriteError::NotWritable { path, .. }
            | AtomicWriteError::Io { path, .. } => path,
        }
    }

    /// What is wrong, without the leading target path.
    pub fn reason(&self) -> String {
        match self {
            AtomicWriteError::NotAFilePath { .. } => "not a file path (it has no file name)".into(),
            AtomicWriteError::Symlink { link_target, .. } => format!(
                "refusing to replace it: it is a symbolic link (to {}), which writing here would \
                 replace with a regular file; write to the link's target explicitly, or remove \
                 the link first",
                link_target.display()
            ),
            AtomicWriteError::NotRegular { what, .. } => format!(
                "refusing to replace it: it is {what}, not a regular file; write to a regular \
                 file or a new path"
            ),
            AtomicWriteError::MissingDirectory { dir, .. } => format!(
                "the directory {} does not exist; create it first",
                dir.display()
            ),
            AtomicWriteError::NotADirectory { dir, .. } => {
                format!("{} is not a directory", dir.display())
            }
            AtomicWriteError::NotWritable { dir, message, .. } => format!(
                "cannot create a file in the directory {}: {message}",
                dir.display()
            ),
            AtomicWriteError::Io { message, .. } => message.clone(),
        }
    }
}

impl std::fmt::Display for AtomicWriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path().display(), self.reason())
    }
}

impl std::error::Error for AtomicWriteError {}

/// Writes `bytes` to `path` atomically (see the [module docs](self)).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_through(path, "", |tmp, mut file| {
        file.write_all(bytes)
            .and_then(|()| file.sync_all())
            .map_err(|e| format!("writing {}: {e}", tmp.display()))
    })
}

/// Like [`write_atomic`], for a writer that wants a path: `write` is given the temporary file
/// (already created and empty; its name ends with `suffix`, say `.png` for an encoder that picks
/// the format from the extension) and must write the whole content into it; its error is
/// reported as the write's. The file is then flushed and renamed over `path`.
pub fn write_atomic_with<F, E>(path: &Path, suffix: &str, write: F) -> Result<(), AtomicWriteError>
where
    F: FnOnce(&Path) -> Result<(), E>,
    E: std::fmt::Display,
{
    write_through(path, suffix, |tmp, file| {
        drop(file);
        write(tmp).map_err(|e| e.to_string())?;
        File::open(tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| format!("flushing {}: {e}", tmp.display()))
    })
}

/// Checks, before long work whose result goes to `path`, that [`write_atomic`] could write it:
/// the directory exists and takes a new file (a temporary is created and removed again), and
/// `path` is absent or a regular file. Nothing at `path` is touched.
pub fn check_writable(path: &Path) -> Result<(), AtomicWriteError> {
    let dir = check_target(path)?;
    let (tmp, file) = create_temporary(path, &dir, "")?;
    drop(file);
    let _ = fs::remove_file(&tmp);
    Ok(())
}

/// Checks `path` can be replaced, creates the temporary, lets `fill` write it, renames it.
fn write_through<F>(path: &Path, suffix: &str, fill: F) -> Result<(), AtomicWriteError>
where
    F: FnOnce(&Path, File) -> Result<(), String>,
{
    let dir = check_target(path)?;
    let (tmp, file) = create_temporary(path, &dir, suffix)?;
    let io = |message: String| AtomicWriteError::Io {
        path: path.to_path_buf(),
        message,
    };
    let result = fill(&tmp, file)
        .map_err(io)
        // The target may have changed while the content was written.
        .and_then(|()| check_target(path).map(|_| ()))
        .and_then(|()| {
            fs::rename(&tmp, path).map_err(|e| io(format!("renaming the temporary file: {e}")))
        });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result?;
    // Make the rename itself durable; a failure here leaves a complete file, so it is ignored.
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// The target's directory (`.` for a bare file name), after checking that it is one and that the
/// target, if it exists, is a regular file and not a symbolic link.
fn check_target(path: &Path) -> Result<PathBuf, AtomicWriteError> {
    let p = || path.to_path_buf();
    if path.file_name().is_none() {
        return Err(AtomicWriteError::NotAFilePath { path: p() });
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(AtomicWriteError::NotADirectory { path: p(), dir }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(AtomicWriteError::MissingDirectory { path: p(), dir });
        }
        Err(e) if e.kind() == io::ErrorKind::NotADirectory => {
            return Err(AtomicWriteError::NotADirectory { path: p(), dir });
        }
        Err(e) => {
            return Err(AtomicWriteError::Io {
                path: p(),
                message: format!("cannot inspect the directory {}: {e}", dir.display()),
            });
        }
    }
    match fs::symlink_metadata(path) {
        Ok(m) => {
            let t = m.file_type();
            if t.is_symlink() {
                let link_target = fs::read_link(path).unwrap_or_else(|_| PathBuf::from("?"));
                return Err(AtomicWriteError::Symlink {
                    path: p(),
                    link_target,
                });
            }
            if !t.is_file() {
                return Err(AtomicWriteError::NotRegular {
                    path: p(),
                    what: describe(&t),
                });
            }
            Ok(dir)
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(dir),
        Err(e) => Err(AtomicWriteError::Io {
            path: p(),
            message: format!("cannot inspect it: {e}"),
        }),
    }
}

/// What a non-regular file is, with its article.
fn describe(t: &fs::FileType) -> &'static str {
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
    }
    "a special file"
}

/// Calls made so far, so two writes of one process never share a temporary name.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Creates a new, empty temporary file beside `path`: `.NAME.tmpPID-NSUFFIX`. It is created
/// exclusively, so a leftover file or link of the same name is never written through.
fn create_temporary(
    path: &Path,
    dir: &Path,
    suffix: &str,
) -> Result<(PathBuf, File), AtomicWriteError> {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let mut last = None;
    for _ in 0..64 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = path.with_file_name(format!(".{name}.tmp{}-{n}{suffix}", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::PermissionDenied | io::ErrorKind::ReadOnlyFilesystem
                ) =>
            {
                return Err(AtomicWriteError::NotWritable {
                    path: path.to_path_buf(),
                    dir: dir.to_path_buf(),
                    message: e.to_string(),
                });
            }
            Err(e) => {
                return Err(AtomicWriteError::Io {
                    path: path.to_path_buf(),
                    message: format!("cannot create a temporary file in {}: {e}", dir.display()),
                });
            }
        }
    }
    Err(AtomicWriteError::Io {
        path: path.to_path_buf(),
        message: format!(
            "cannot create a temporary file in {}: {}",
            dir.display(),
            last.map_or_else(|| "no free name".to_string(), |e| e.to_string())
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty folder under the system temporary directory.
    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("s2g_atomic_{name}_{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn regular_files_are_created_and_replaced_leaving_no_temporary() {
        let dir = scratch("regular");
        let p = dir.join("a.json");
        write_atomic(&p, b"one").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, b"two, longer").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two, longer");
        write_atomic(&p, b"").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"");
        // The path variant: the temporary ends with the suffix and becomes the target.
        let q = dir.join("b.img");
        write_atomic_with(&q, ".png", |tmp: &Path| {
            assert_eq!(tmp.parent(), Some(dir.as_path()));
            assert_eq!(tmp.extension().and_then(|e| e.to_str()), Some("png"));
            assert_eq!(fs::read(tmp).unwrap(), b"", "created empty");
            fs::write(tmp, b"pixels")
        })
        .unwrap();
        assert_eq!(fs::read(&q).unwrap(), b"pixels");
        assert_eq!(names(&dir), ["a.json", "b.img"]);
        // A failing writer leaves the old file and no temporary.
        let e = write_atomic_with(&q, ".png", |_: &Path| Err("encoder gave up")).unwrap_err();
        assert!(e.to_string().contains("encoder gave up"), "{e}");
        assert_eq!(fs::read(&q).unwrap(), b"pixels");
        assert_eq!(names(&dir), ["a.json", "b.img"]);
        // A path without a file name is an error, not a panic.
        assert!(matches!(
            write_atomic(Path::new("/"), b"x"),
            Err(AtomicWriteError::NotAFilePath { .. })
        ));
        fs::remove_dir_all(&dir).ok();
    }

    #[cfg(unix)]
    #[test]
    fn symlinks_are_refused_and_left_unchanged() {
        let dir = scratch("symlink");
        let real = dir.join("real.json");
        fs::write(&real, b"old").unwrap();
        let link = dir.join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = write_atomic(&link, b"new").unwrap_err();
        assert!(matches!(e, AtomicWriteError::Symlink { .. }), "{e:?}");
        let text = e.to_string();
        assert!(text.contains(&link.display().to_string()), "{text}");
        assert!(text.contains("symbolic link"), "{text}");
        assert!(text.contains("link's target"), "{text}");
        assert!(text.contains(&real.display().to_string()), "{text}");
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read_link(&link).unwrap(), real);
        assert_eq!(fs::read(&real).unwrap(), b"old");
        // A dangling link is refused too, not replaced.
        let dangling = dir.join("dangling.json");
        std::os::unix::fs::symlink(dir.join("nowhere.json"), &dangling).unwrap();
        let e = write_atomic(&dangling, b"new").unwrap_err();
        assert!(matches!(e, AtomicWriteError::Symlink { .. }), "{e:?}");
        assert!(!dir.join("nowhere.json").exists());
        assert_eq!(names(&dir), ["dangling.json", "link.json", "real.json"]);
        // Writing to the link's target explicitly works.
        write_atomic(&real, b"new").unwrap();
        assert_eq!(fs::read(&link).unwrap(), b"new");
        fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn directories_are_refused() {
        let dir = scratch("directory");
        let target = dir.join("out.json");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("inside.txt"), b"keep").unwrap();
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(matches!(e, AtomicWriteError::NotRegular { .. }), "{e:?}");
        let text = e.to_string();
        assert!(text.contains(&target.display().to_string()), "{text}");
        assert!(text.contains("a directory, not a regular file"), "{text}");
        assert_eq!(check_writable(&target), Err(e));
        check_writable(&dir.join("new.json")).unwrap();
        assert!(target.is_dir());
        assert_eq!(fs::read(target.join("inside.txt")).unwrap(), b"keep");
        assert_eq!(names(&dir), ["out.json"]);
        fs::remove_dir_all(&dir).ok();
    }

    #[cfg(unix)]
    #[test]
    fn sockets_are_refused() {
        use std::os::unix::fs::FileTypeExt;
        let dir = scratch("socket");
        let target = dir.join("run.json");
        let _listener = std::os::unix::net::UnixListener::bind(&target).unwrap();
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(matches!(e, AtomicWriteError::NotRegular { .. }), "{e:?}");
        assert!(e.to_string().contains("a socket"), "{e}");
        assert!(
            fs::symlink_metadata(&target)
                .unwrap()
                .file_type()
                .is_socket()
        );
        assert_eq!(names(&dir), ["run.json"]);
        fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_missing_directory_is_a_clear_error() {
        let dir = scratch("missing");
        let target = dir.join("no/such/dir/x.json");
        let e = write_atomic(&target, b"x").unwrap_err();
        assert!(
            matches!(&e, AtomicWriteError::MissingDirectory { dir: d, .. } if d == &dir.join("no/such/dir")),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(text.contains(&target.display().to_string()), "{text}");
        assert!(text.contains("does not exist"), "{text}");
        assert_eq!(check_writable(&target), Err(e.clone()));
        assert!(!e.reason().contains("x.json"), "{}", e.reason());
        // A "directory" that is a file.
        fs::write(dir.join("file"), b"").unwrap();
        let e = write_atomic(&dir.join("file/x.json"), b"x").unwrap_err();
        assert!(matches!(e, AtomicWriteError::NotADirectory { .. }), "{e:?}");
        assert!(e.to_string().contains("is not a directory"), "{e}");
        assert_eq!(names(&dir), ["file"]);
        fs::remove_dir_all(&dir).ok();
    }
}
