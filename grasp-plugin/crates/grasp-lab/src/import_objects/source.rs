//! Where `import-objects` reads its meshes: Python wheels (zip files) or extracted wheels
//! (folders), named by their package and version.

use std::io::Read;
use std::path::{Path, PathBuf};

/// One package the meshes come from.
pub enum PackageSource {
    /// A `.whl` (zip) file, read without extracting it.
    Wheel {
        /// The wheel file.
        path: PathBuf,
        /// Its open archive.
        archive: Box<zip::ZipArchive<std::fs::File>>,
    },
    /// An extracted wheel (`python3 -m zipfile -e X.whl DIR` or `unzip X.whl -d DIR`).
    Folder {
        /// Its root folder.
        path: PathBuf,
    },
}

/// A package source with the name and version read from its file or `*.dist-info` name.
pub struct Package {
    /// Distribution name, e.g. `pybullet`.
    pub name: String,
    /// Version, e.g. `3.2.7`.
    pub version: String,
    /// Where its files are.
    pub source: PackageSource,
}

/// Splits `name-version-…` (wheel file and `dist-info` naming) into name and version.
fn name_and_version(stem: &str) -> Option<(String, String)> {
    let mut parts = stem.split('-');
    let name = parts.next()?.to_owned();
    let version = parts.next()?.trim_end_matches(".dist").to_owned();
    (!name.is_empty() && !version.is_empty()).then_some((name, version))
}

impl Package {
    /// Opens a wheel file or an extracted wheel folder.
    pub fn open(path: &Path) -> Result<Package, String> {
        let shown = path.display();
        if path.is_dir() {
            let dist_info = std::fs::read_dir(path)
                .map_err(|e| format!("{shown}: {e}"))?
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .find(|n| n.ends_with(".dist-info"))
                .ok_or_else(|| {
                    format!("{shown}: no *.dist-info folder (not an extracted wheel)")
                })?;
            let (name, version) = name_and_version(dist_info.trim_end_matches(".dist-info"))
                .ok_or_else(|| format!("{shown}: cannot read name-version from {dist_info}"))?;
            return Ok(Package {
                name,
                version,
                source: PackageSource::Folder {
                    path: path.to_path_buf(),
                },
            });
        }
        let file_name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("{shown}: not a file name"))?;
        let (name, version) = name_and_version(file_name.trim_end_matches(".whl"))
            .ok_or_else(|| format!("{shown}: not a wheel name (NAME-VERSION-…whl)"))?;
        let file = std::fs::File::open(path).map_err(|e| format!("{shown}: {e}"))?;
        let archive =
            zip::ZipArchive::new(file).map_err(|e| format!("{shown}: not a zip file: {e}"))?;
        Ok(Package {
            name,
            version,
            source: PackageSource::Wheel {
                path: path.to_path_buf(),
                archive: Box::new(archive),
            },
        })
    }

    /// The file name of the wheel or folder (what the manifest records).
    pub fn label(&self) -> String {
        let p = match &self.source {
            PackageSource::Wheel { path, .. } | PackageSource::Folder { path } => path,
        };
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The bytes of the file at `inner` (a `/`-separated path inside the package).
    pub fn read(&mut self, inner: &str) -> Result<Vec<u8>, String> {
        let label = self.label();
        match &mut self.source {
            PackageSource::Wheel { archive, .. } => {
                let mut entry = archive
                    .by_name(inner)
                    .map_err(|e| format!("{label}: {inner}: {e}"))?;
                let mut bytes = Vec::new();
                entry
                    .read_to_end(&mut bytes)
                    .map_err(|e| format!("{label}: {inner}: {e}"))?;
                Ok(bytes)
            }
            PackageSource::Folder { path } => {
                let file = path.join(inner);
                std::fs::read(&file).map_err(|e| format!("{}: {e}", file.display()))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::name_and_version;

    #[test]
    fn wheel_and_dist_info_names_split_into_name_and_version() {
        assert_eq!(
            name_and_version("pybullet-3.2.7-cp311-cp311-manylinux_2_17_x86_64"),
            Some(("pybullet".into(), "3.2.7".into()))
        );
        assert_eq!(
            name_and_version("robosuite-1.5.2"),
            Some(("robosuite".into(), "1.5.2".into()))
        );
        assert_eq!(name_and_version("nodash"), None);
    }
}
