//! `prior-quality --objects-dir DIR`: a folder of mesh files as the held-out objects. Their
//! labelled ground truth (antipodal grasps with hold-test labels, which coverage and the
//! discriminator's AUC need) is generated once into `OUT/objects_dir_data` by the same pipeline
//! as `steer2grasp data --objects-dir DIR --arm single` (resumable; refused if the meshes
//! changed), and every object of it is measured.

use std::path::{Path, PathBuf};

use grasp_core::robot::Gripper;
use grasp_train::data::generate::GeneratorConfig;
use grasp_train::data::mesh_folder::MeshFolder;
use grasp_train::data::physics_labels::PhysicsHoldTest;
use grasp_train::data::pipeline::{ArmKind, DatasetPlan, run_with_objects};

/// Positive grasps kept per object (the `steer2grasp data` default).
const MAX_POSITIVES: usize = 80;

/// Generates (or completes) the single-arm dataset of the meshes in `dir` under `out` and
/// returns its folder.
pub fn dataset_of_folder(dir: &Path, out: &Path, gripper: &Gripper) -> Result<PathBuf, String> {
    let meshes = MeshFolder::scan(dir)?;
    let data = out.join("objects_dir_data");
    let plan = DatasetPlan {
        out: data.clone(),
        arm: ArmKind::Single,
        objects: meshes.files.len(),
        holdout_every: 1, // every object is a test object
        seed: 0,
        config: GeneratorConfig {
            max_positives: MAX_POSITIVES,
            ..GeneratorConfig::default()
        },
        force_new: false,
    };
    let physics = PhysicsHoldTest::default();
    let summary = run_with_objects(&plan, Some(&meshes), gripper, Some(&physics), &|e| {
        eprintln!("ground truth of {}: {} grasps", e.id, e.grasps)
    })
    .map_err(|e| e.to_string())?;
    for f in &summary.failures {
        eprintln!("warning: {f}");
    }
    println!(
        "ground truth of {} meshes in {} ({}):\n{summary}",
        meshes.files.len(),
        dir.display(),
        data.display()
    );
    Ok(data)
}
