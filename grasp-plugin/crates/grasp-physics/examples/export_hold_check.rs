//! Exports what an independent re-implementation of the hold test needs from a dataset folder
//! written by `steer2grasp data`: each object's triangle mesh (the dataset stores only its
//! procedural spec or mesh file), the gripper's boxes, and optionally this crate's own verdicts
//! with the failing pull, for the MuJoCo cross-check in `tools/mujoco_hold/`.
//!
//! ```text
//! cargo run --release -p grasp-physics --example export_hold_check -- DATASET_DIR OUT_DIR [--rapier] [--no-torsion] [--vhacd]
//! ```
//!
//! Writes `OUT_DIR/meshes/<id>.obj`, `OUT_DIR/parts/<id>.json` (the exact convex parts of a
//! procedural object, which both judges collide; absent for user meshes),
//! `OUT_DIR/gripper_<name>.json` and, with `--rapier`,
//! `OUT_DIR/rapier/<id>.json` (one `HoldResult` per single-arm grasp, default `HoldConfig`, all
//! six pulls run). `--no-torsion` sets `pad_patch_radius = 0` (the point-contact model) and
//! writes to `OUT_DIR/rapier_no_torsion/` instead. The rapier body is the one every judge uses
//! (`HoldObject::from_object`: exact convex parts for procedural objects); `--vhacd` forces the
//! previous VHACD path (`MeshMode::Auto`) and appends `_vhacd` to the folder. Each object's line
//! on stderr gives its part count and the batch wall time per grasp.

use std::path::{Path, PathBuf};

use grasp_core::grasp::dataset::{ObjectDataset, rows_to_pose};
use grasp_core::io::mesh::save_obj;
use grasp_core::object::{Object, load_object};
use grasp_core::robot::Gripper;
use grasp_physics::{HoldConfig, HoldObject, MeshMode, hold_test_batch};

fn rebuild(data: &ObjectDataset, dir: &Path) -> Result<Object, String> {
    let record = &data.object;
    if let Some(spec) = &record.spec {
        return Object::from_spec(spec, record.density).map_err(|e| e.to_string());
    }
    if let Some(mesh) = &record.mesh_file {
        return load_object(&dir.join(mesh), record.scale)
            .and_then(|o| o.with_density(record.density))
            .map_err(|e| e.to_string());
    }
    Err("neither spec nor mesh_file".into())
}

/// Writes the object's exact convex parts (`{"parts": [[[x, y, z], …], …]}`, object frame), the
/// geometry the rapier side collides, or removes a stale file when the object has none (a user
/// mesh: the MuJoCo side then decomposes the mesh itself).
fn write_parts(object: &Object, path: &Path) -> Result<(), String> {
    let Some(parts) = object.convex_parts() else {
        return match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(format!("{}: {e}", path.display()))
            }
            _ => Ok(()),
        };
    };
    let parts: Vec<Vec<[f64; 3]>> = parts
        .iter()
        .map(|p| p.points.iter().map(|v| [v.x, v.y, v.z]).collect())
        .collect();
    let doc = serde_json::json!({ "parts": parts });
    std::fs::write(path, doc.to_string()).map_err(|e| format!("{}: {e}", path.display()))
}

fn gripper_json(g: &Gripper) -> serde_json::Value {
    let v = |x: &nalgebra::Vector3<f64>| serde_json::json!([x.x, x.y, x.z]);
    serde_json::json!({
        "name": g.name,
        "palm": { "center": v(&g.palm.center), "half_extents": v(&g.palm.half_extents) },
        "finger_half_extents": v(&g.finger_half_extents),
        "finger_center_z": g.finger_center_z,
        "min_opening": g.min_opening,
        "max_opening": g.max_opening,
    })
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flags: Vec<&str> = args
        .iter()
        .filter(|a| a.starts_with("--"))
        .map(|s| s.as_str())
        .collect();
    let paths: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let [dir, out] = paths.as_slice() else {
        return Err(
            "usage: export_hold_check DATASET_DIR OUT_DIR [--rapier] [--no-torsion] [--vhacd]"
                .into(),
        );
    };
    let (dir, out) = (PathBuf::from(dir), PathBuf::from(out));
    let rapier = flags.contains(&"--rapier");
    let vhacd = flags.contains(&"--vhacd");
    let mut cfg = HoldConfig {
        stop_at_first_failure: false,
        ..HoldConfig::default()
    };
    let mut rapier_dir = if flags.contains(&"--no-torsion") {
        cfg.pad_patch_radius = 0.0;
        "rapier_no_torsion".to_string()
    } else {
        "rapier".to_string()
    };
    if vhacd {
        rapier_dir.push_str("_vhacd");
    }
    let rapier_dir = out.join(rapier_dir);
    for d in [out.join("meshes"), out.join("parts"), rapier_dir.clone()] {
        std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e == "json")
                // The run's own records (manifest, the `data` command's inputs) are no objects.
                && p.file_name().is_none_or(|n| n != "manifest.json" && n != "inputs.json")
        })
        .collect();
    files.sort();
    for path in files {
        let data = ObjectDataset::load(&path).map_err(|e| e.to_string())?;
        let id = &data.object.id;
        let object = rebuild(&data, &dir).map_err(|e| format!("{id}: {e}"))?;
        save_obj(object.mesh(), &out.join("meshes").join(format!("{id}.obj")))
            .map_err(|e| format!("{id}: {e}"))?;
        write_parts(&object, &out.join("parts").join(format!("{id}.json")))
            .map_err(|e| format!("{id}: {e}"))?;
        let gripper = match data.gripper.as_str() {
            "franka_hand" => Gripper::franka_hand(),
            "robotiq_2f85" => Gripper::robotiq_2f85(),
            other => return Err(format!("{id}: unknown gripper {other}")),
        };
        let gpath = out.join(format!("gripper_{}.json", gripper.name));
        std::fs::write(&gpath, gripper_json(&gripper).to_string())
            .map_err(|e| format!("{}: {e}", gpath.display()))?;
        let (mut parts_used, mut per_grasp) = (0, 0.0);
        if rapier && !data.grasps.is_empty() {
            let (mass, com) = (object.mass(), Some(object.center_of_mass()));
            let body = if vhacd {
                HoldObject::from_mesh(object.mesh(), MeshMode::Auto, mass, com)
            } else {
                HoldObject::from_object(&object, mass, com)
            }
            .map_err(|e| format!("{id}: {e}"))?;
            parts_used = body.num_parts();
            let poses = data
                .grasps
                .iter()
                .map(|g| rows_to_pose(&g.pose))
                .collect::<Result<Vec<_>, _>>()?;
            let started = std::time::Instant::now();
            let results = hold_test_batch(&body, &gripper, &poses, &cfg);
            per_grasp = started.elapsed().as_secs_f64() / poses.len() as f64;
            let results: Vec<serde_json::Value> = results
                .into_iter()
                .map(|r| match r {
                    Ok(r) => serde_json::to_value(r).unwrap_or(serde_json::Value::Null),
                    Err(e) => serde_json::json!({ "error": e.to_string() }),
                })
                .collect();
            let rpath = rapier_dir.join(format!("{id}.json"));
            let doc = serde_json::json!({ "id": id, "config": cfg, "results": results });
            std::fs::write(&rpath, doc.to_string())
                .map_err(|e| format!("{}: {e}", rpath.display()))?;
        }
        let kind = data.object.spec.as_ref().map_or("mesh", |s| s.kind());
        if rapier && !data.grasps.is_empty() {
            eprintln!(
                "{id} ({kind}): {} grasps, {parts_used} parts, {:.3} s per grasp (batch wall time)",
                data.grasps.len(),
                per_grasp
            );
        } else {
            eprintln!("{id} ({kind}): {} grasps", data.grasps.len());
        }
    }
    Ok(())
}
