//! Resolving the mesh file names of a URDF: `package://NAME/rest` against a package search path
//! (as ROS does with `ROS_PACKAGE_PATH`), `file://` and absolute paths as they are, and relative
//! paths against the URDF's folder.
//!
//! A package `NAME` is a folder named `NAME` without a `package.xml`, or any folder whose
//! `package.xml` says `<name>NAME</name>`. Each search-path entry is itself a candidate, then
//! its sub-folders are searched down to [`MAX_SEARCH_DEPTH`] levels (ROS crawls the same way; a
//! package's own sub-folders are not searched for further packages). Entries are tried in order,
//! sub-folders in name order, so the result is deterministic.

use std::path::{Path, PathBuf};

use quick_xml::Reader;
use quick_xml::events::Event;

/// How many folder levels below a search-path entry are searched for a package.
pub const MAX_SEARCH_DEPTH: usize = 4;

/// The folders `package://` URIs are looked up in, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PackageSearchPath {
    /// Search-path entries, first match wins.
    pub dirs: Vec<PathBuf>,
}

impl PackageSearchPath {
    /// `first` (e.g. a scene's `package_path`, already resolved) followed by the entries of a
    /// `ROS_PACKAGE_PATH`-style value (colon-separated; empty entries skipped).
    pub fn new(first: Vec<PathBuf>, ros_package_path: Option<&str>) -> Self {
        let mut dirs = first;
        if let Some(value) = ros_package_path {
            dirs.extend(
                value
                    .split(':')
                    .filter(|s| !s.trim().is_empty())
                    .map(PathBuf::from),
            );
        }
        Self { dirs }
    }

    /// [`PackageSearchPath::new`] with the process's `ROS_PACKAGE_PATH` environment variable.
    pub fn with_ros_package_path(first: Vec<PathBuf>) -> Self {
        let env = std::env::var("ROS_PACKAGE_PATH").ok();
        Self::new(first, env.as_deref())
    }

    /// The folder of package `name`, or an error naming the package and every folder searched.
    pub fn find_package(&self, name: &str) -> Result<PathBuf, String> {
        for dir in &self.dirs {
            if let Some(found) = search(dir, name, MAX_SEARCH_DEPTH) {
                return Ok(found);
            }
        }
        let searched = if self.dirs.is_empty() {
            "no folders: the search path is empty (set the scene's `package_path` or \
             ROS_PACKAGE_PATH)"
                .to_string()
        } else {
            self.dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        Err(format!(
            "ROS package '{name}' not found; searched (with sub-folders, {MAX_SEARCH_DEPTH} levels): {searched}"
        ))
    }

    /// Resolves a URDF mesh file name: `package://NAME/rest`, `file://PATH`, an absolute path, or
    /// a path relative to `urdf_dir`.
    pub fn resolve(&self, filename: &str, urdf_dir: &Path) -> Result<PathBuf, String> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, inside) = rest.split_once('/').unwrap_or((rest, ""));
            if package.is_empty() {
                return Err(format!("'{filename}' names no package"));
            }
            return Ok(self.find_package(package)?.join(inside));
        }
        let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        Ok(if path.is_absolute() {
            path.to_path_buf()
        } else {
            urdf_dir.join(path)
        })
    }
}

/// The package name a folder declares in its `package.xml`, if it has one that says.
pub fn declared_package_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let mut reader = Reader::from_str(&text);
    let mut depth = 0usize;
    let mut in_name = false;
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                depth += 1;
                in_name = depth == 2 && e.name().as_ref() == b"name";
            }
            Ok(Event::End(_)) => {
                depth = depth.saturating_sub(1);
                in_name = false;
            }
            Ok(Event::Text(t)) if in_name => {
                return t.decode().ok().map(|s| s.trim().to_string());
            }
            Ok(Event::Eof) | Err(_) => return None,
            _ => {}
        }
    }
}

fn search(dir: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    if !dir.is_dir() {
        return None;
    }
    match declared_package_name(dir) {
        Some(declared) if declared == name => return Some(dir.to_path_buf()),
        // A package does not hold other packages (as rospack crawls).
        Some(_) => return None,
        None if dir.join("package.xml").is_file() => return None,
        None if dir.file_name().is_some_and(|f| f == name) => return Some(dir.to_path_buf()),
        None => {}
    }
    if depth == 0 {
        return None;
    }
    let mut children: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    children.sort();
    children.iter().find_map(|c| search(c, name, depth - 1))
}
