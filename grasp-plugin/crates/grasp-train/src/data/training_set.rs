//! Dataset folders as training sets for the learned priors.
//!
//! A folder written by [`super::pipeline::run`] holds one JSON file per object and a
//! `manifest.json` naming each object's split (`train` or `val`). The files store the object's
//! recipe (procedural spec or mesh file), not its cloud, so the cloud is re-sampled here from the
//! rebuilt surface, seeded per object: the same folder and seed give the same training set.
//! Grasps are read in the object frame (the frame the files use) and converted to [`SE3`].

use std::path::{Path, PathBuf};

use manifolds::SE3;
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::Deserialize;

use grasp_core::grasp::dataset::{DatasetError, ObjectDataset, rows_to_pose};
use grasp_core::object::{Object, SampleOptions, load_object};
use grasp_priors::{InMemoryDataset, ObjectGrasps};

/// Which objects of a folder to load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    /// Objects marked `train` in the manifest.
    Train,
    /// Held-out objects (`val`).
    Validation,
    /// Every object.
    All,
}

impl Split {
    fn admits(self, split: &str) -> bool {
        match self {
            Split::Train => split == "train",
            Split::Validation => split == "val",
            Split::All => true,
        }
    }
}

#[derive(Deserialize)]
struct Manifest {
    objects: Vec<ManifestLine>,
}

#[derive(Deserialize)]
struct ManifestLine {
    id: String,
    split: String,
}

/// One object of a loaded folder, with what a trainer and an evaluator need.
#[derive(Debug, Clone)]
pub struct LoadedObject {
    /// Object id (file stem).
    pub id: String,
    /// The rebuilt object (mesh, mass properties), in its own frame.
    pub object: Object,
    /// Cloud, grasps, labels and positive pairs, in the object frame.
    pub grasps: ObjectGrasps,
    /// The file it came from.
    pub file: PathBuf,
}

/// Loads the objects of `split` from the dataset folder `dir`, sampling `points` surface points
/// per object with a per-object seed derived from `seed`. Objects without any grasp or pair are
/// skipped (the generator writes them when the gripper cannot hold an object at all).
pub fn load_folder(
    dir: &Path,
    split: Split,
    points: usize,
    seed: u64,
) -> Result<Vec<LoadedObject>, DatasetError> {
    let manifest_path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest_path).map_err(|e| DatasetError::Io {
        path: manifest_path.clone(),
        message: e.to_string(),
    })?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| DatasetError::Invalid {
        path: manifest_path.clone(),
        message: e.to_string(),
    })?;
    let mut out = Vec::new();
    for (index, line) in manifest.objects.iter().enumerate() {
        if !split.admits(&line.split) {
            continue;
        }
        let file = dir.join(format!("{}.json", line.id));
        let data = ObjectDataset::load(&file)?;
        if data.grasps.is_empty() && data.pairs.is_empty() {
            continue;
        }
        let invalid = |message: String| DatasetError::Invalid {
            path: file.clone(),
            message,
        };
        let object = rebuild_object(&data, dir).map_err(invalid)?;
        let mut rng =
            StdRng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let cloud = object
            .sample_surface(&SampleOptions::new(points), &mut rng)
            .map_err(|e| invalid(format!("sampling the surface: {e}")))?;
        let grasps = to_grasps(
            &data,
            cloud
                .points()
                .iter()
                .map(|p| [p.x as f32, p.y as f32, p.z as f32])
                .collect(),
        )
        .map_err(invalid)?;
        out.push(LoadedObject {
            id: line.id.clone(),
            object,
            grasps,
            file,
        });
    }
    Ok(out)
}

/// The objects of a folder as an in-memory training set.
pub fn training_set(objects: &[LoadedObject]) -> InMemoryDataset {
    InMemoryDataset {
        objects: objects.iter().map(|o| o.grasps.clone()).collect(),
    }
}

/// A translation scale κ for the chart: the reciprocal of the largest per-axis distance between
/// a positive grasp (or pair member) and its object's cloud centroid, so every training target
/// lies inside the clipping box `[−1, 1]`; rounded down to two significant digits so the
/// value reads well in a config file. `None` when there is no positive grasp.
pub fn suggest_kappa(set: &InMemoryDataset) -> Option<f64> {
    let mut reach: f64 = 0.0;
    for o in &set.objects {
        if o.cloud.is_empty() {
            continue;
        }
        let n = o.cloud.len() as f64;
        let c = o.cloud.iter().fold([0.0f64; 3], |acc, p| {
            [
                acc[0] + p[0] as f64 / n,
                acc[1] + p[1] as f64 / n,
                acc[2] + p[2] as f64 / n,
            ]
        });
        for g in o.positives().chain(o.pairs.iter().flatten()) {
            for (gd, cd) in g.translation.iter().zip(&c) {
                reach = reach.max((gd - cd).abs());
            }
        }
    }
    if reach <= 0.0 {
        return None;
    }
    let kappa = 1.0 / reach;
    let magnitude = 10f64.powf(kappa.log10().floor() - 1.0);
    // Rounded to a whole multiple of `magnitude`, then cleaned of binary noise (5.1, not
    // 5.1000000000000005) so the config file reads as written.
    let rounded = (kappa / magnitude).floor() * magnitude;
    Some((rounded * 1e9).round() / 1e9)
}

fn rebuild_object(data: &ObjectDataset, dir: &Path) -> Result<Object, String> {
    let record = &data.object;
    if let Some(spec) = &record.spec {
        return Object::from_spec(spec, record.density).map_err(|e| format!("object.spec: {e}"));
    }
    if let Some(mesh) = &record.mesh_file {
        let path = dir.join(mesh);
        return load_object(&path, record.scale)
            .and_then(|o| o.with_density(record.density))
            .map_err(|e| format!("object.mesh_file: {e}"));
    }
    Err("object: neither `spec` nor `mesh_file` is set".into())
}

fn to_grasps(data: &ObjectDataset, cloud: Vec<[f32; 3]>) -> Result<ObjectGrasps, String> {
    let pose = |rows: &grasp_core::grasp::dataset::Pose4, field: String| {
        rows_to_pose(rows)
            .map(|iso| SE3::from_isometry(&iso))
            .map_err(|e| format!("{field}: {e}"))
    };
    let mut grasps = Vec::with_capacity(data.grasps.len());
    let mut labels = Vec::with_capacity(data.grasps.len());
    for (i, g) in data.grasps.iter().enumerate() {
        grasps.push(pose(&g.pose, format!("grasps[{i}].pose"))?);
        labels.push(g.success);
    }
    let mut pairs = Vec::new();
    for (i, p) in data.pairs.iter().enumerate().filter(|(_, p)| p.success) {
        pairs.push([
            pose(&p.poses[0], format!("pairs[{i}].poses[0]"))?,
            pose(&p.poses[1], format!("pairs[{i}].poses[1]"))?,
        ]);
    }
    Ok(ObjectGrasps {
        cloud,
        grasps,
        labels,
        pairs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use manifolds::{LieGroup, SO3};
    use nalgebra::Vector3;

    fn object_with(cloud: Vec<[f32; 3]>, grasp_t: Vector3<f64>, label: bool) -> ObjectGrasps {
        ObjectGrasps {
            cloud,
            grasps: vec![SE3::new(SO3::identity(), grasp_t)],
            labels: vec![label],
            pairs: vec![],
        }
    }

    #[test]
    fn kappa_maps_the_farthest_positive_grasp_inside_the_unit_box() {
        let cloud = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];
        let set = InMemoryDataset {
            objects: vec![
                object_with(cloud.clone(), Vector3::new(0.0, 0.0, 0.23), true),
                // A negative grasp far away must not shrink κ.
                object_with(cloud, Vector3::new(5.0, 0.0, 0.0), false),
            ],
        };
        let kappa = suggest_kappa(&set).unwrap();
        assert!(kappa * 0.23 <= 1.0 && kappa * 0.23 > 0.95, "κ = {kappa}");
        assert_eq!(kappa, 4.3);
    }

    #[test]
    fn kappa_is_none_without_positives() {
        let set = InMemoryDataset {
            objects: vec![object_with(vec![[0.0; 3]], Vector3::x(), false)],
        };
        assert_eq!(suggest_kappa(&set), None);
    }

    #[test]
    fn a_missing_manifest_names_the_file() {
        let err = load_folder(Path::new("/nonexistent/dataset"), Split::Train, 10, 0).unwrap_err();
        assert!(
            err.to_string()
                .contains("/nonexistent/dataset/manifest.json"),
            "{err}"
        );
    }
}
