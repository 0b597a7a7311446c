//! Grasp dataset files: one JSON file per object.
//!
//! A file holds the object description (its procedural spec or mesh file, scale, mass, centre of
//! mass), the gripper, single grasps (4×4 row-major poses of the gripper base frame in the object
//! frame, GraspGen convention), dual-arm pairs, their quality scores and labels, and the
//! generator settings that made it. Files are written atomically (a temporary file renamed into
//! place), so an interrupted run never leaves a half-written file behind, and a resumed run can
//! trust every file it finds.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix4};
use serde::{Deserialize, Serialize};

use crate::object::ObjectSpec;

/// The format version written by this code; readers reject other versions.
pub const FORMAT_VERSION: u32 = 1;

/// A 4×4 homogeneous transform, row-major.
pub type Pose4 = [[f64; 4]; 4];

/// Converts a pose to the file's row-major 4×4 form.
pub fn pose_to_rows(pose: &Isometry3<f64>) -> Pose4 {
    let m = pose.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// Largest translation (m) a stored pose may have, `|t| ≤ MAX_POSE_TRANSLATION`: far beyond any
/// scene a robot works in, and small enough that a picture or a search fitted around the pose
/// stays bounded (a grasp at 1e9 m made `render` run for minutes and take gigabytes). The same
/// bound as a scene file's positions ([`crate::scene::file::MAX_POSITION`]).
pub const MAX_POSE_TRANSLATION: f64 = crate::scene::file::MAX_POSITION;

/// Reads a row-major 4×4 rigid transform back, checking that it is one and that its translation
/// is at most [`MAX_POSE_TRANSLATION`] from the origin.
pub fn rows_to_pose(rows: &Pose4) -> Result<Isometry3<f64>, String> {
    let m = Matrix4::from_fn(|r, c| rows[r][c]);
    let pose = manifolds::SE3::from_matrix4(&m)
        .map(|x| x.to_isometry())
        .map_err(|e| e.to_string())?;
    let t = pose.translation.vector;
    // `amax` first: the norm of a vector with a 1e300 entry overflows.
    if !(t.amax() <= MAX_POSE_TRANSLATION && t.norm() <= MAX_POSE_TRANSLATION) {
        return Err(format!(
            "translation ({:e}, {:e}, {:e}) m is farther than the limit of {MAX_POSE_TRANSLATION} m \
             from the origin (|t| must be at most {MAX_POSE_TRANSLATION} m)",
            t.x, t.y, t.z
        ));
    }
    Ok(pose)
}

/// Which object a file describes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectRecord {
    /// Identifier, unique within a dataset (also the file stem).
    pub id: String,
    /// The procedural description, for generated objects.
    pub spec: Option<ObjectSpec>,
    /// The mesh file, for user meshes (relative to the dataset folder or absolute).
    pub mesh_file: Option<String>,
    /// Uniform scale applied to the mesh file.
    pub scale: f64,
    /// Density used for the mass (kg/m³).
    pub density: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the object frame (m).
    pub center_of_mass: [f64; 3],
}

/// One single-arm grasp and its labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspRecord {
    /// Gripper-base pose in the object frame.
    pub pose: Pose4,
    /// Contact width the jaws close to (m); 0 for grasps not built from contacts.
    pub width: f64,
    /// Soft-finger ε-quality of the two contacts (0 when not in force closure).
    pub quality: f64,
    /// Whether the physics hold test passed, when it was run.
    pub hold: Option<bool>,
    /// The training label: the hold test when it ran, else force closure.
    pub success: bool,
}

/// One dual-arm pair and its labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairRecord {
    /// The two gripper-base poses in the object frame.
    pub poses: [Pose4; 2],
    /// Contact widths of the two grasps (m).
    pub widths: [f64; 2],
    /// ε-quality of the four contacts together (dual force closure when > 0).
    pub quality: f64,
    /// Whether the two-gripper hold test passed, when it was run.
    pub hold: Option<bool>,
    /// The training label: the hold test when it ran, else dual force closure.
    pub success: bool,
}

/// Everything known about one object's grasps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDataset {
    /// Must equal [`FORMAT_VERSION`].
    pub format_version: u32,
    /// The object.
    pub object: ObjectRecord,
    /// Gripper name (`franka_hand`, `robotiq_2f85`).
    pub gripper: String,
    /// Single grasps.
    pub grasps: Vec<GraspRecord>,
    /// Dual-arm pairs (empty for single-arm datasets).
    pub pairs: Vec<PairRecord>,
    /// The generator settings and seed, as JSON, so a file says how it was made.
    pub generator: serde_json::Value,
}

/// Why a dataset file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// Reading or writing failed.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        message: String,
    },
    /// The file is not a valid dataset file.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the field.
        message: String,
    },
}

impl ObjectDataset {
    /// Writes the file atomically: to a temporary sibling, then renamed over `path`
    /// ([`crate::io::atomic::write_atomic`]; a symbolic link or a non-regular file at `path` is
    /// refused).
    pub fn save(&self, path: &Path) -> Result<(), DatasetError> {
        let text = serde_json::to_string(self).map_err(|e| DatasetError::Invalid {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        crate::io::atomic::write_atomic(path, text.as_bytes()).map_err(|e| DatasetError::Io {
            path: path.to_path_buf(),
            message: e.reason(),
        })
    }

    /// Reads and checks a file: version, finite numbers, rigid poses.
    pub fn load(path: &Path) -> Result<Self, DatasetError> {
        let text = std::fs::read_to_string(path).map_err(|e| DatasetError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let invalid = |message: String| DatasetError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let data: ObjectDataset =
            serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if data.format_version != FORMAT_VERSION {
            return Err(invalid(format!(
                "format_version: expected {FORMAT_VERSION}, got {}",
                data.format_version
            )));
        }
        for (i, g) in data.grasps.iter().enumerate() {
            rows_to_pose(&g.pose).map_err(|e| invalid(format!("grasps[{i}].pose: {e}")))?;
            if !(g.width.is_finite() && g.quality.is_finite()) {
                return Err(invalid(format!(
                    "grasps[{i}]: width and quality must be finite"
                )));
            }
        }
        for (i, p) in data.pairs.iter().enumerate() {
            for (k, pose) in p.poses.iter().enumerate() {
                rows_to_pose(pose).map_err(|e| invalid(format!("pairs[{i}].poses[{k}]: {e}")))?;
            }
            if !p.quality.is_finite() {
                return Err(invalid(format!("pairs[{i}].quality must be finite")));
            }
        }
        Ok(data)
    }

    /// Fraction of single grasps labelled successful (0 with no grasp).
    pub fn grasp_success_rate(&self) -> f64 {
        rate(self.grasps.iter().map(|g| g.success))
    }

    /// Fraction of pairs labelled successful (0 with no pair).
    pub fn pair_success_rate(&self) -> f64 {
        rate(self.pairs.iter().map(|p| p.success))
    }
}

fn rate(labels: impl Iterator<Item = bool>) -> f64 {
    let (mut yes, mut all) = (0usize, 0usize);
    for l in labels {
        yes += l as usize;
        all += 1;
    }
    if all == 0 {
        0.0
    } else {
        yes as f64 / all as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::object::BoxParams;
    use nalgebra::{Translation3, UnitQuaternion};

    fn sample() -> ObjectDataset {
        let pose = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0),
        );
        ObjectDataset {
            format_version: FORMAT_VERSION,
            object: ObjectRecord {
                id: "box_0001".into(),
                spec: Some(ObjectSpec::Box(BoxParams {
                    size: [0.1, 0.06, 0.2],
                })),
                mesh_file: None,
                scale: 1.0,
                density: 500.0,
                mass: 0.6,
                center_of_mass: [0.0, 0.0, 0.1],
            },
            gripper: "franka_hand".into(),
            grasps: vec![GraspRecord {
                pose: pose_to_rows(&pose),
                width: 0.06,
                quality: 0.02,
                hold: Some(true),
                success: true,
            }],
            pairs: vec![PairRecord {
                poses: [pose_to_rows(&pose), pose_to_rows(&Isometry3::identity())],
                widths: [0.06, 0.05],
                quality: 0.0,
                hold: None,
                success: false,
            }],
            generator: serde_json::json!({ "seed": 7 }),
        }
    }

    #[test]
    fn round_trip_is_identical() {
        let dir = std::env::temp_dir().join(format!("s2g_dataset_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("box_0001.json");
        let data = sample();
        data.save(&path).unwrap();
        assert!(!path.with_extension("json.tmp").exists());
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["box_0001.json"], "no temporary is left");
        assert_eq!(ObjectDataset::load(&path).unwrap(), data);
        let back = rows_to_pose(&data.grasps[0].pose).unwrap();
        assert_eq!(pose_to_rows(&back), data.grasps[0].pose);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn poses_beyond_the_translation_limit_are_refused() {
        let mut rows = pose_to_rows(&Isometry3::identity());
        rows[0][3] = MAX_POSE_TRANSLATION;
        assert!(rows_to_pose(&rows).is_ok(), "the limit itself is accepted");
        for big in [1e300, -1e9, 1000.5] {
            rows[0][3] = big;
            let e = rows_to_pose(&rows).unwrap_err();
            assert!(e.contains("limit of 1000 m"), "{e}");
        }
        rows[0][3] = 800.0;
        rows[1][3] = 800.0;
        assert!(rows_to_pose(&rows).is_err(), "|t| counts, not each entry");
        // A dataset file with such a grasp names the field.
        let dir = std::env::temp_dir().join(format!("s2g_dataset_far_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("far.json");
        let mut data = sample();
        data.grasps[0].pose[2][3] = 1e300;
        data.save(&path).unwrap();
        let e = ObjectDataset::load(&path).unwrap_err().to_string();
        assert!(e.contains("grasps[0].pose") && e.contains("1000 m"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_files_name_the_file_and_field() {
        let dir = std::env::temp_dir().join(format!("s2g_dataset_bad_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.json");
        let mut data = sample();
        data.grasps[0].pose[0][0] = 2.0; // not a rotation
        data.save(&path).unwrap();
        let e = ObjectDataset::load(&path).unwrap_err().to_string();
        assert!(
            e.contains("bad.json") && e.contains("grasps[0].pose"),
            "{e}"
        );
        std::fs::write(&path, "{}").unwrap();
        assert!(
            ObjectDataset::load(&path)
                .unwrap_err()
                .to_string()
                .contains("bad.json")
        );
        let mut data = sample();
        data.format_version = 99;
        data.save(&path).unwrap();
        assert!(
            ObjectDataset::load(&path)
                .unwrap_err()
                .to_string()
                .contains("format_version")
        );
        assert!(
            ObjectDataset::load(&dir.join("missing.json"))
                .unwrap_err()
                .to_string()
                .contains("missing.json")
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
