//! Run folders that resume: an input fingerprint and an advisory lock.
//!
//! The commands that write a run folder and resume it when rerun (`data`, `train`, `eval`) open
//! it through [`RunFolder::open`], which
//!
//! 1. takes the folder's advisory lock, [`LOCK_FILE`]: a file created with `create_new` that
//!    holds the process id. A second process is refused while the first runs. A lock left by a
//!    process that is no longer running (a kill, a crash) is reported with the command that
//!    removes it, and never broken silently: only the user knows no other machine writes there.
//! 2. compares the run's [`Inputs`] (the settings that change what the run writes) with the
//!    fingerprint stored in [`INPUTS_FILE`] by the run that started the folder. A resume with
//!    other inputs is refused with every changed input named, old and new value. A folder that
//!    holds files but no fingerprint (written by an older version, or by something else) is
//!    refused too, since what made it is unknown.
//! 3. with `force_new` (the commands' `--force-new`) starts afresh instead: everything in the
//!    folder (but the lock) is moved into a new sibling folder `<dir>.old-<k>` (the first free
//!    `k ≥ 1`), so nothing is deleted, and the new fingerprint is written.
//!
//! The lock is removed when the [`RunFolder`] is dropped.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;

/// The lock file's name inside a run folder.
pub const LOCK_FILE: &str = ".lock";
/// The input fingerprint's name inside a run folder.
pub const INPUTS_FILE: &str = "inputs.json";

/// The inputs of a run, by name, as text (`seed` → `0`). Order does not matter.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Inputs(BTreeMap<String, String>);

impl Inputs {
    /// No inputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) input `name` with `value`'s `Display` text.
    pub fn with(mut self, name: &str, value: impl std::fmt::Display) -> Self {
        self.0.insert(name.to_owned(), value.to_string());
        self
    }

    /// The value of `name`, if set.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.0.get(name).map(String::as_str)
    }

    /// Every changed input as `name: was OLD, now NEW` (`(none)` for an input one side lacks).
    pub fn changes_from(&self, old: &Inputs) -> Vec<String> {
        let mut names: Vec<&String> = self.0.keys().chain(old.0.keys()).collect();
        names.sort();
        names.dedup();
        let none = "(none)".to_owned();
        names
            .into_iter()
            .filter_map(|n| {
                let (a, b) = (
                    old.0.get(n).unwrap_or(&none),
                    self.0.get(n).unwrap_or(&none),
                );
                (a != b).then(|| format!("{n}: was {a}, now {b}"))
            })
            .collect()
    }

    /// Reads the fingerprint of `dir`, `None` if it has none.
    pub fn load(dir: &Path) -> Result<Option<Inputs>, RunFolderError> {
        let path = dir.join(INPUTS_FILE);
        let text = match fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(RunFolderError::io(&path, e)),
        };
        serde_json::from_str::<BTreeMap<String, String>>(&text)
            .map(|m| Some(Inputs(m)))
            .map_err(|e| RunFolderError::BadFingerprint {
                path,
                message: e.to_string(),
            })
    }

    fn save(&self, dir: &Path) -> Result<(), RunFolderError> {
        let path = dir.join(INPUTS_FILE);
        let text =
            serde_json::to_string_pretty(&self.0).map_err(|e| RunFolderError::io(&path, e))?;
        write_atomic(&path, text.as_bytes()).map_err(|e| RunFolderError::Io {
            path,
            message: e.reason(),
        })
    }
}

/// FNV-1a (64-bit) of `bytes` as 16 hex digits: a short identity for files whose content is an
/// input (a config, a dataset manifest). Not cryptographic.
pub fn fnv1a64_hex(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    format!("{h:016x}")
}

/// Why a run folder could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunFolderError {
    /// Another process holds the lock and is running.
    #[error(
        "{}: another process (pid {pid}) is writing this run folder; wait for it to finish or \
         use another folder",
        path.display()
    )]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// Its process id.
        pid: String,
    },
    /// The lock's process is no longer running (or the lock is unreadable).
    #[error(
        "{}: stale lock of pid {pid}, which is no longer running (killed or crashed?); if no \
         other process or machine writes this folder, remove it (rm {}) and rerun",
        path.display(),
        path.display()
    )]
    StaleLock {
        /// The lock file.
        path: PathBuf,
        /// The process id it holds (as written).
        pid: String,
    },
    /// The folder's run had other inputs.
    #[error(
        "{}: this run folder holds a run with other inputs ({}); rerun with the same settings \
         to resume it, use another folder, or pass --force-new to move the old run aside and \
         start afresh",
        dir.display(),
        changes.join("; ")
    )]
    ChangedInputs {
        /// The folder.
        dir: PathBuf,
        /// `name: was OLD, now NEW`, one per changed input.
        changes: Vec<String>,
    },
    /// The folder holds files but no fingerprint.
    #[error(
        "{}: the folder holds files ({first}, …) but no {INPUTS_FILE}, so the settings that \
         wrote them are unknown; use another folder, or pass --force-new to move them aside \
         and start afresh",
        dir.display()
    )]
    UnknownContent {
        /// The folder.
        dir: PathBuf,
        /// One of its entries.
        first: String,
    },
    /// `inputs.json` is not a fingerprint.
    #[error("{}: not a run fingerprint ({message}); restore it or pass --force-new", path.display())]
    BadFingerprint {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A file-system operation failed.
    #[error("{}: {message}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// What the operating system said.
        message: String,
    },
}

impl RunFolderError {
    fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        RunFolderError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}

/// An open, locked run folder (see the [module docs](self)); the lock goes when it is dropped.
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    lock: PathBuf,
    moved_to: Option<PathBuf>,
    resumed: bool,
}

impl RunFolder {
    /// Creates `dir` if needed, locks it, and checks or stores `inputs` (see the module docs).
    pub fn open(dir: &Path, inputs: &Inputs, force_new: bool) -> Result<RunFolder, RunFolderError> {
        fs::create_dir_all(dir).map_err(|e| RunFolderError::io(dir, e))?;
        let lock = acquire_lock(dir)?;
        let mut folder = RunFolder {
            dir: dir.to_path_buf(),
            lock,
            moved_to: None,
            resumed: false,
        };
        let others = folder.entries()?;
        if force_new {
            if !others.is_empty() {
                folder.moved_to = Some(folder.move_aside(&others)?);
            }
        } else {
            match Inputs::load(dir)? {
                Some(old) => {
                    let changes = inputs.changes_from(&old);
                    if !changes.is_empty() {
                        return Err(RunFolderError::ChangedInputs {
                            dir: dir.to_path_buf(),
                            changes,
                        });
                    }
                    folder.resumed = true;
                }
                None => {
                    if let Some(first) = others.first() {
                        return Err(RunFolderError::UnknownContent {
                            dir: dir.to_path_buf(),
                            first: first.to_string_lossy().into_owned(),
                        });
                    }
                }
            }
        }
        inputs.save(dir)?;
        Ok(folder)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where `force_new` moved the previous content, if there was any.
    pub fn moved_to(&self) -> Option<&Path> {
        self.moved_to.as_deref()
    }

    /// Whether the folder held a run of the same inputs (a resume).
    pub fn resumed(&self) -> bool {
        self.resumed
    }

    /// The folder's entries other than the lock.
    fn entries(&self) -> Result<Vec<std::ffi::OsString>, RunFolderError> {
        let mut names: Vec<_> = fs::read_dir(&self.dir)
            .map_err(|e| RunFolderError::io(&self.dir, e))?
            .filter_map(|e| e.ok().map(|e| e.file_name()))
            .filter(|n| n != LOCK_FILE)
            .collect();
        names.sort();
        Ok(names)
    }

    fn move_aside(&self, names: &[std::ffi::OsString]) -> Result<PathBuf, RunFolderError> {
        let base = self
            .dir
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches('/')
            .to_owned();
        let mut k = 1;
        let target = loop {
            let p = PathBuf::from(format!("{base}.old-{k}"));
            match fs::create_dir(&p) {
                Ok(()) => break p,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => k += 1,
                Err(e) => return Err(RunFolderError::io(&p, e)),
            }
        };
        for n in names {
            let to = target.join(n);
            fs::rename(self.dir.join(n), &to).map_err(|e| {
                RunFolderError::io(
                    &self.dir.join(n),
                    format!("moving it to {}: {e}", to.display()),
                )
            })?;
        }
        Ok(target)
    }
}

impl Drop for RunFolder {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.lock);
    }
}

/// Creates the lock file of `dir` holding this process's id, or says who holds it.
fn acquire_lock(dir: &Path) -> Result<PathBuf, RunFolderError> {
    let path = dir.join(LOCK_FILE);
    match fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&path)
    {
        Ok(mut f) => {
            write!(f, "{}", std::process::id()).map_err(|e| RunFolderError::io(&path, e))?;
            Ok(path)
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let pid = fs::read_to_string(&path)
                .unwrap_or_default()
                .trim()
                .to_owned();
            if pid.parse::<u32>().is_ok_and(process_is_running) {
                Err(RunFolderError::Locked { path, pid })
            } else {
                let pid = if pid.is_empty() {
                    "(unreadable)".into()
                } else {
                    pid
                };
                Err(RunFolderError::StaleLock { path, pid })
            }
        }
        Err(e) => Err(RunFolderError::io(&path, e)),
    }
}

/// Whether process `pid` runs. Without `/proc` (not Linux) every lock counts as held.
fn process_is_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("s2g-runfolder-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_resume_with_other_inputs_is_refused_naming_old_and_new_values() {
        let d = tmp("changed");
        let a = Inputs::new().with("seed", 0).with("lr", 0.001);
        drop(RunFolder::open(&d, &a, false).unwrap());
        fs::write(d.join("out.txt"), "x").unwrap();
        let same = RunFolder::open(&d, &a, false).unwrap();
        assert!(same.resumed());
        drop(same);
        let b = Inputs::new().with("seed", 1).with("lr", 0.001);
        let e = RunFolder::open(&d, &b, false).unwrap_err().to_string();
        assert!(
            e.contains("seed: was 0, now 1") && !e.contains("lr:"),
            "{e}"
        );
        assert!(e.contains("--force-new"), "{e}");
        // --force-new moves the old run aside, whole.
        let f = RunFolder::open(&d, &b, true).unwrap();
        let old = f.moved_to().unwrap().to_path_buf();
        assert_eq!(fs::read_to_string(old.join("out.txt")).unwrap(), "x");
        assert!(!d.join("out.txt").exists());
        assert_eq!(Inputs::load(&d).unwrap().unwrap(), b);
        drop(f);
        fs::remove_dir_all(&d).ok();
        fs::remove_dir_all(&old).ok();
    }

    #[test]
    fn a_folder_with_files_but_no_fingerprint_is_refused() {
        let d = tmp("unknown");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join("manifest.json"), "{}").unwrap();
        let e = RunFolder::open(&d, &Inputs::new().with("seed", 0), false).unwrap_err();
        assert!(matches!(e, RunFolderError::UnknownContent { .. }), "{e}");
        fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_second_opener_is_refused_and_a_stale_lock_is_reported_not_broken() {
        let d = tmp("lock");
        let i = Inputs::new();
        let first = RunFolder::open(&d, &i, false).unwrap();
        let e = RunFolder::open(&d, &i, false).unwrap_err();
        assert!(matches!(e, RunFolderError::Locked { .. }), "{e}");
        drop(first);
        assert!(!d.join(LOCK_FILE).exists());
        // A pid that cannot be running (above Linux's pid_max).
        fs::write(d.join(LOCK_FILE), "4294967294").unwrap();
        let e = RunFolder::open(&d, &i, false).unwrap_err().to_string();
        assert!(
            e.contains("stale lock of pid 4294967294") && e.contains("rm "),
            "{e}"
        );
        assert!(
            d.join(LOCK_FILE).exists(),
            "the stale lock is left in place"
        );
        fs::remove_dir_all(&d).ok();
    }
}
