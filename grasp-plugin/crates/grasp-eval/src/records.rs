//! `results.jsonl`: one JSON line per (scene, method) run, appended as runs finish and flushed
//! line by line, so a killed run loses at most the line being written. Resume reads the file
//! and skips keys that already have a successful record; failed runs are retried.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::error::{EvalError, io_err};
use super::metrics::SceneMetrics;
use super::outcome::GraspOutcome;

/// The file name inside a run directory.
pub const RESULTS_FILE: &str = "results.jsonl";

/// One (scene, method) result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// Scene id.
    pub scene: String,
    /// Method name.
    pub method: String,
    /// Grasps (pairs) requested.
    pub n: usize,
    /// Seed passed to the method.
    pub seed: u64,
    /// Metrics, `None` if the run failed.
    pub metrics: Option<SceneMetrics>,
    /// Generation latency (s).
    pub seconds: Option<f64>,
    /// Peak memory (bytes; see `eval::memory` for what it measures).
    pub peak_memory_bytes: Option<u64>,
    /// The runner's error, if it failed.
    pub error: Option<String>,
    /// The outcomes themselves, so tables can be recomputed if a metric changes.
    pub grasps: Vec<GraspOutcome>,
}

impl Record {
    /// The resume/merge key.
    pub fn key(&self) -> (String, String) {
        (self.scene.clone(), self.method.clone())
    }
}

/// Reads every record of a results file, in file order. A final line without a newline is a
/// write cut off by a kill and is ignored; any other bad line is an error naming `file:line`.
pub fn read_records(path: &Path) -> Result<Vec<Record>, EvalError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io_err(path)(e)),
    };
    let complete = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Record>(line) {
            Ok(r) => out.push(r),
            Err(_) if i + 1 == lines.len() && !complete => break,
            Err(e) => {
                return Err(EvalError::Parse {
                    path: path.to_path_buf(),
                    line: i + 1,
                    message: e.to_string(),
                });
            }
        }
    }
    Ok(out)
}

/// Reads every record of a results file that must be complete (a shard to merge): unlike
/// [`read_records`], a missing file or a cut-off last line is an error, naming the file.
pub fn read_complete_records(path: &Path) -> Result<Vec<Record>, EvalError> {
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    if !bytes.is_empty() && !bytes.ends_with(b"\n") {
        let line = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
        return Err(EvalError::Parse {
            path: path.to_path_buf(),
            line,
            message: "the last line is cut off (no newline; the run was killed while writing \
                      it): resume the run (rerun its eval command) before merging"
                .into(),
        });
    }
    read_records(path)
}

/// The latest record per key (later lines win: a retry after a failure replaces it).
pub fn latest(records: Vec<Record>) -> BTreeMap<(String, String), Record> {
    let mut map = BTreeMap::new();
    for r in records {
        map.insert(r.key(), r);
    }
    map
}

/// An append-only results log shared by worker threads.
#[derive(Debug)]
pub struct ResultsLog {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl ResultsLog {
    /// Opens (creating) `<dir>/results.jsonl` for appending, first terminating a cut-off last
    /// line so the next record starts on a line of its own.
    pub fn open(dir: &Path) -> Result<Self, EvalError> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let path = dir.join(RESULTS_FILE);
        let needs_newline = std::fs::read(&path)
            .map(|b| !b.is_empty() && !b.ends_with(b"\n"))
            .unwrap_or(false);
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(io_err(&path))?;
        if needs_newline {
            file.write_all(b"\n").map_err(io_err(&path))?;
        }
        Ok(ResultsLog {
            path,
            file: Mutex::new(file),
        })
    }

    /// The log's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one record as a single `write` of a whole line, then flushes.
    pub fn append(&self, record: &Record) -> Result<(), EvalError> {
        let mut line =
            serde_json::to_string(record).map_err(|e| EvalError::Input(e.to_string()))?;
        line.push('\n');
        let mut f = self
            .file
            .lock()
            .map_err(|_| EvalError::Input("results log lock poisoned".into()))?;
        f.write_all(line.as_bytes()).map_err(io_err(&self.path))?;
        f.flush().map_err(io_err(&self.path))
    }
}

/// Joins the results of several run directories (shards). Each results file must be complete
/// ([`read_complete_records`]), and the same key in two directories is an error: shards
/// partition the scenes, so an overlap means the shards were not from one partition.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<BTreeMap<(String, String), Record>, EvalError> {
    let mut all: BTreeMap<(String, String), (Record, PathBuf)> = BTreeMap::new();
    for d in dirs {
        for (k, r) in latest(read_complete_records(&d.join(RESULTS_FILE))?) {
            if let Some((_, from)) = all.get(&k) {
                return Err(EvalError::Input(format!(
                    "scene `{}` method `{}` appears in both {} and {}; were these shards of one run?",
                    k.0,
                    k.1,
                    from.display(),
                    d.display()
                )));
            }
            all.insert(k, (r, d.clone()));
        }
    }
    Ok(all.into_iter().map(|(k, (r, _))| (k, r)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(scene: &str) -> Record {
        Record {
            scene: scene.into(),
            method: "m".into(),
            n: 1,
            seed: 0,
            metrics: None,
            seconds: None,
            peak_memory_bytes: None,
            error: Some("x".into()),
            grasps: vec![],
        }
    }

    #[test]
    fn cut_off_last_line_is_ignored_and_repaired_but_bad_middle_lines_are_errors() {
        let dir = std::env::temp_dir().join(format!("s2g_records_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let log = ResultsLog::open(&dir).unwrap();
        log.append(&rec("a")).unwrap();
        drop(log);
        let path = dir.join(RESULTS_FILE);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"scene\":\"b\",\"meth").unwrap();
        drop(f);
        assert_eq!(read_records(&path).unwrap().len(), 1);
        let log = ResultsLog::open(&dir).unwrap();
        log.append(&rec("c")).unwrap();
        let e = read_records(&path).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}:2: ", path.display())), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
