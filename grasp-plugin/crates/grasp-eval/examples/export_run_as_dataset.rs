//! Turns the single-arm grasps of an evaluation run (`steer2grasp eval … --hold`) into dataset
//! files of the `steer2grasp data` format, so that the MuJoCo cross-check of the hold test
//! (`tools/mujoco_hold/`) can re-judge the grasps each method returned, not only a dataset's.
//!
//! ```text
//! cargo run --release -p grasp-eval --example export_run_as_dataset -- RUN_DIR OUT_DIR [--gripper franka_hand|robotiq_2f85]
//! ```
//!
//! For every line of `RUN_DIR/results.jsonl` (one scene and method) it rebuilds the scene's
//! object from `RUN_DIR/scenes/<scene>.toml` exactly as the evaluation does
//! (`EvalScene::from_scene`, density 500 kg/m³), moves each returned grasp from the world into
//! the object frame and writes `OUT_DIR/<scene>__<method>.json`: the object's spec, mass and
//! centre of mass, one grasp per returned grasp with `hold` = the run's own physics verdict, and
//! `generator = {scene, method, run}` so that `tools/mujoco_hold/by_method.py` can group the
//! verdicts by method. Lines without hold verdicts, dual-arm lines and failed lines are skipped
//! (and counted).

use std::path::{Path, PathBuf};

use grasp_core::grasp::dataset::{GraspRecord, ObjectDataset, ObjectRecord, pose_to_rows};
use grasp_core::object::DEFAULT_DENSITY;
use grasp_core::scene::Scene;
use grasp_eval::case::EvalScene;
use grasp_eval::outcome::GraspOutcome;
use grasp_train::data::pipeline::ArmKind;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

fn world_pose(p: &[f64; 7]) -> Isometry3<f64> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5]));
    Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), q)
}

struct Counts {
    written: usize,
    grasps: usize,
    skipped: Vec<String>,
}

fn export_line(
    line: &serde_json::Value,
    run: &Path,
    out: &Path,
    gripper: &str,
    counts: &mut Counts,
) -> Result<(), String> {
    let scene_id = line["scene"].as_str().ok_or("a line without `scene`")?;
    let method = line["method"].as_str().ok_or("a line without `method`")?;
    let tag = format!("{scene_id} / {method}");
    if !line["error"].is_null() {
        counts.skipped.push(format!("{tag}: the run failed"));
        return Ok(());
    }
    let grasps: Vec<GraspOutcome> = serde_json::from_value(line["grasps"].clone())
        .map_err(|e| format!("{tag}: grasps: {e}"))?;
    if grasps.iter().any(|g| g.poses.len() != 1) {
        counts
            .skipped
            .push(format!("{tag}: not single-arm (or no poses)"));
        return Ok(());
    }
    if grasps.iter().any(|g| g.hold.is_none()) {
        counts
            .skipped
            .push(format!("{tag}: no hold verdicts (run eval with --hold)"));
        return Ok(());
    }
    let scene_file = run.join("scenes").join(format!("{scene_id}.toml"));
    let scene = Scene::load(&scene_file).map_err(|e| format!("{}: {e}", scene_file.display()))?;
    let case = EvalScene::from_scene(scene_id, ArmKind::Single, scene, DEFAULT_DENSITY)
        .map_err(|e| e.to_string())?;
    let to_object = case.object_to_world.inverse();
    let id = format!("{scene_id}__{method}");
    let records = grasps
        .iter()
        .map(|g| GraspRecord {
            pose: pose_to_rows(&(to_object * world_pose(&g.poses[0]))),
            width: 0.0,
            quality: g.quality,
            hold: g.hold,
            success: g.hold == Some(true),
        })
        .collect::<Vec<_>>();
    let com = case.object.center_of_mass();
    let data = ObjectDataset {
        format_version: 1,
        object: ObjectRecord {
            id: id.clone(),
            spec: case.object_spec.clone(),
            mesh_file: None,
            scale: 1.0,
            density: DEFAULT_DENSITY,
            mass: case.object.mass(),
            center_of_mass: [com.x, com.y, com.z],
        },
        gripper: gripper.to_owned(),
        grasps: records,
        pairs: vec![],
        generator: serde_json::json!({ "scene": scene_id, "method": method, "run": run.display().to_string() }),
    };
    let path = out.join(format!("{id}.json"));
    data.save(&path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    counts.written += 1;
    counts.grasps += grasps.len();
    Ok(())
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut gripper = "franka_hand".to_owned();
    let mut paths = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--gripper" => {
                gripper = it.next().ok_or("--gripper needs a name")?.clone();
            }
            _ => paths.push(PathBuf::from(a)),
        }
    }
    let [run, out] = paths.as_slice() else {
        return Err("usage: export_run_as_dataset RUN_DIR OUT_DIR [--gripper NAME]".into());
    };
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let results = run.join("results.jsonl");
    let text =
        std::fs::read_to_string(&results).map_err(|e| format!("{}: {e}", results.display()))?;
    let mut counts = Counts {
        written: 0,
        grasps: 0,
        skipped: vec![],
    };
    for (n, raw) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let line: serde_json::Value = serde_json::from_str(raw)
            .map_err(|e| format!("{} line {}: {e}", results.display(), n + 1))?;
        export_line(&line, run, out, &gripper, &mut counts)?;
    }
    println!(
        "wrote {} files ({} grasps) to {}; skipped {}",
        counts.written,
        counts.grasps,
        out.display(),
        counts.skipped.len()
    );
    for s in &counts.skipped {
        println!("  skipped {s}");
    }
    Ok(())
}
