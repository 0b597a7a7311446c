//! A folder of user mesh files (STL, OBJ, PLY, glTF/GLB) as the objects of a dataset run,
//! instead of procedural draws: `steer2grasp data --objects-dir DIR`.
//!
//! The files are taken sorted by name, so object `i` is always the same file; each object's id
//! is its file stem (made of letters, digits, `_` and `-`). Every file's name and sha256 go into
//! the run's fingerprint, so a resume after a mesh changed, appeared or vanished is refused.

use std::path::{Path, PathBuf};

use grasp_priors::sha256::sha256_hex;

use grasp_core::io::mesh::is_mesh_file;
use grasp_core::object::{Object, load_object};

/// One mesh file of the folder.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// Object id (the sanitised file stem).
    pub id: String,
    /// The file's name in the folder.
    pub name: String,
    /// Its absolute path (what the dataset records as `mesh_file`).
    pub path: PathBuf,
    /// sha256 of its bytes, hex.
    pub sha256: String,
}

/// The mesh files of a folder, sorted by name.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFolder {
    /// The folder, as given.
    pub dir: PathBuf,
    /// Its mesh files.
    pub files: Vec<MeshFile>,
}

fn sanitised_id(stem: &str) -> String {
    stem.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl MeshFolder {
    /// Lists and hashes the mesh files directly in `dir` (other files are ignored). An empty
    /// folder, an unreadable file or two files with the same id are errors naming the folder.
    pub fn scan(dir: &Path) -> Result<MeshFolder, String> {
        let shown = dir.display();
        let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| format!("{shown}: {e}"))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file() && is_mesh_file(p))
            .collect();
        paths.sort();
        if paths.is_empty() {
            return Err(format!(
                "{shown}: no mesh files (.stl, .obj, .ply, .glb, .gltf)"
            ));
        }
        let mut files: Vec<MeshFile> = Vec::with_capacity(paths.len());
        for path in paths {
            let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let stem = path
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let id = sanitised_id(&stem);
            if let Some(other) = files.iter().find(|f| f.id == id) {
                return Err(format!(
                    "{shown}: {} and {name} would both be object `{id}`; rename one",
                    other.name
                ));
            }
            let absolute = std::path::absolute(&path).unwrap_or(path);
            files.push(MeshFile {
                id,
                name,
                path: absolute,
                sha256: sha256_hex(&bytes),
            });
        }
        Ok(MeshFolder {
            dir: dir.to_path_buf(),
            files,
        })
    }

    /// The fingerprint entries: `objects_dir.file.NAME` → the file's sha256, one per file (so a
    /// refused resume names each changed, added or removed file).
    pub fn fingerprint(&self) -> Vec<(String, String)> {
        self.files
            .iter()
            .map(|f| (format!("objects_dir.file.{}", f.name), f.sha256.clone()))
            .collect()
    }

    /// Loads file `index` as a watertight object of `density` (the file's units are metres).
    pub fn object(&self, index: usize, density: f64) -> Result<Object, String> {
        let file = self
            .files
            .get(index)
            .ok_or_else(|| format!("{}: no mesh file {index}", self.dir.display()))?;
        load_object(&file.path, 1.0)
            .and_then(|o| o.with_density(density))
            .map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::io::mesh::{box_mesh, save_obj, save_stl_binary};
    use nalgebra::Vector3;

    #[test]
    fn a_folder_lists_meshes_sorted_and_its_fingerprint_follows_the_contents() {
        let dir = std::env::temp_dir().join(format!("s2g_mesh_folder_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let m = box_mesh(Vector3::new(0.02, 0.03, 0.04));
        save_obj(&m, &dir.join("b box.obj")).unwrap();
        save_stl_binary(&m, &dir.join("a.stl")).unwrap();
        std::fs::write(dir.join("notes.txt"), "not a mesh").unwrap();
        let f = MeshFolder::scan(&dir).unwrap();
        let ids: Vec<&str> = f.files.iter().map(|f| f.id.as_str()).collect();
        assert_eq!(ids, ["a", "b_box"]);
        assert!((f.object(1, 500.0).unwrap().volume() - 0.04 * 0.06 * 0.08).abs() < 1e-12);
        let before = f.fingerprint();
        save_obj(
            &box_mesh(Vector3::new(0.02, 0.03, 0.05)),
            &dir.join("b box.obj"),
        )
        .unwrap();
        assert_ne!(MeshFolder::scan(&dir).unwrap().fingerprint(), before);
        save_obj(&m, &dir.join("a.obj")).unwrap();
        let e = MeshFolder::scan(&dir).unwrap_err();
        assert!(e.contains("would both be object `a`"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
        let e = MeshFolder::scan(&dir).unwrap_err();
        assert!(e.contains("s2g_mesh_folder"), "{e}");
    }

    #[test]
    fn a_dataset_of_a_mesh_folder_records_the_files_and_refuses_a_resume_after_a_change() {
        use crate::data::generate::GeneratorConfig;
        use crate::data::pipeline::{ArmKind, DatasetPlan, run_with_objects};
        use grasp_core::grasp::dataset::ObjectDataset;
        use grasp_core::robot::Gripper;
        let base = std::env::temp_dir().join(format!("s2g_mesh_run_{}", std::process::id()));
        let (meshes, out) = (base.join("meshes"), base.join("out"));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&meshes).unwrap();
        let mut brick = box_mesh(Vector3::new(0.02, 0.03, 0.05));
        for v in &mut brick.vertices {
            v.z += 0.05;
        }
        save_obj(&brick, &meshes.join("brick.obj")).unwrap();
        save_stl_binary(
            &box_mesh(Vector3::new(0.025, 0.025, 0.025)),
            &meshes.join("cube.stl"),
        )
        .unwrap();
        let plan = DatasetPlan {
            out: out.clone(),
            arm: ArmKind::Single,
            objects: 99, // ignored: one object per file
            holdout_every: 1,
            seed: 0,
            config: GeneratorConfig {
                max_positives: 5,
                surface_points: 60,
                ..GeneratorConfig::default()
            },
            force_new: false,
        };
        let g = Gripper::franka_hand();
        let folder = MeshFolder::scan(&meshes).unwrap();
        let s = run_with_objects(&plan, Some(&folder), &g, None, &|_| {}).unwrap();
        assert_eq!((s.objects, s.generated), (2, 2), "{:?}", s.failures);
        let d = ObjectDataset::load(&out.join("brick.json")).unwrap();
        assert!(d.object.spec.is_none());
        let recorded = PathBuf::from(d.object.mesh_file.unwrap());
        assert!(recorded.is_absolute() && recorded.ends_with("brick.obj"));
        assert!(!d.grasps.is_empty());
        // Same files: a resume keeps both.
        let again = run_with_objects(&plan, Some(&folder), &g, None, &|_| {}).unwrap();
        assert_eq!(again.generated, 0);
        // A changed mesh: refused, naming the file.
        save_obj(
            &box_mesh(Vector3::new(0.02, 0.03, 0.04)),
            &meshes.join("brick.obj"),
        )
        .unwrap();
        let changed = MeshFolder::scan(&meshes).unwrap();
        let e = run_with_objects(&plan, Some(&changed), &g, None, &|_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("objects_dir.file.brick.obj: was"), "{e}");
        std::fs::remove_dir_all(&base).ok();
    }
}
