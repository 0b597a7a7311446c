//! The large-scale random scenes of paper Sec. V-B: per object, up to four walls (N, S, E, W,
//! each kept with probability ½ at a random distance), the object on a table or on the floor,
//! one Panda base (two for dual arm) at a random position with a heading roughly toward the
//! object. A scene is kept only if the exhaustive antipodal sampler ([`super::sampler`]) finds at
//! least one executable (reachable, collision-free) grasp or pair in it; otherwise the slot draws
//! again, up to [`LargeScaleConfig::max_attempts`] times.
//!
//! **Seeds.** Objects (the first graspable draw, see [`object_spec`]) come from `object::random_single_arm` / `random_dual_arm`, seeded by
//! [`stream_seed`] of the run seed with the domain tag [`EVAL_OBJECT_STREAM`]. Training data
//! (`steer2grasp data --seed 0`) seeds object `i` with `SplitMix64(0 ^ i·φ)`; the tag mixes a
//! 64-bit constant into the input first, so the evaluation objects form a different stream and
//! coincide with a training object only by a 64-bit hash collision. Each scene slot
//! `(object, scene, attempt)` has its own seed, so slots are generated in any order, in
//! parallel or sharded, with identical results.
//!
//! **Files.** Scenes are [`SceneFile`] values, the object a `procedural` shape (the object
//! library's frame: resting on z = 0), written out as self-contained TOML (`<dir>/<id>.toml`).

use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::case::EvalScene;
use super::error::{EvalError, io_err, write_atomic};

use super::sampler::{SamplerConfig, SceneEvaluator, candidates};
use grasp_core::grasp::antipodal::{AntipodalConfig, SolidObject, sample_grasps};
use grasp_core::object::{
    DEFAULT_DENSITY, Object, ObjectSpec, SampleOptions, random_dual_arm, random_single_arm,
};
use grasp_core::reward::EvaluatorOptions;
use grasp_core::robot::Gripper;
use grasp_core::scene::{
    ObjectSpec as SceneObjectSpec, ObstacleSpec, PoseSpec, RobotSpec, Scene, SceneFile, ShapeSpec,
};
use grasp_train::data::pipeline::ArmKind;

/// Domain tag of the evaluation object stream (ASCII "s2g-eval").
pub const EVAL_OBJECT_STREAM: u64 = 0x7332_672d_6576_616c;
/// Domain tag of the evaluation scene-layout stream (ASCII "s2g-scen").
pub const EVAL_SCENE_STREAM: u64 = 0x7332_672d_7363_656e;

/// SplitMix64 finaliser: decorrelates neighbouring inputs.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed for `parts` within the stream `tag` of run `seed`.
pub fn stream_seed(seed: u64, tag: u64, parts: &[u64]) -> u64 {
    parts
        .iter()
        .fold(mix(seed ^ tag), |acc, &p| mix(acc ^ mix(p)))
}

/// Settings of a large-scale scene set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LargeScaleConfig {
    /// Single or dual arm.
    pub arm: ArmKind,
    /// Built-in robot model at every base (the paper: `"panda"`).
    pub robot: String,
    /// Objects (paper: 18 single-arm, 12 dual-arm).
    pub objects: usize,
    /// Kept scenes per object (paper: 50).
    pub scenes_per_object: usize,
    /// Run seed.
    pub seed: u64,
    /// Draws per scene slot before giving up on it.
    pub max_attempts: usize,
    /// The exhaustive feasibility sampler.
    pub sampler: SamplerConfig,
}

impl LargeScaleConfig {
    /// The paper's defaults for `arm`: 18 or 12 objects, 50 scenes each, Panda.
    pub fn paper(arm: ArmKind, seed: u64) -> Self {
        LargeScaleConfig {
            arm,
            robot: "panda".into(),
            objects: match arm {
                ArmKind::Single => 18,
                ArmKind::Dual => 12,
            },
            scenes_per_object: 50,
            seed,
            max_attempts: 40,
            sampler: SamplerConfig::default(),
        }
    }

    /// Every scene slot `(object, scene)`, in canonical order (object-major).
    pub fn slots(&self) -> Vec<(usize, usize)> {
        (0..self.objects)
            .flat_map(|o| (0..self.scenes_per_object).map(move |s| (o, s)))
            .collect()
    }
}

/// One kept scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LargeScaleScene {
    /// Scene id, e.g. `single_o03_s017`.
    pub id: String,
    /// Object index.
    pub object: usize,
    /// Scene index within the object.
    pub scene: usize,
    /// The draw that was kept (0 = first).
    pub attempt: usize,
    /// The procedural object.
    pub object_spec: ObjectSpec,
    /// The scene file (self-contained: the object is a procedural shape).
    pub file: SceneFile,
    /// Executable grasps the sampler found (of `candidates` evaluated before stopping).
    pub executable: usize,
    /// Candidates evaluated.
    pub candidates: usize,
}

/// Redraws of an object before giving up on finding a graspable one.
const OBJECT_REDRAWS: u64 = 32;

/// The object spec of object `index` of the run: the first draw of its stream that the Franka
/// Hand can grasp at all (some antipodal grasp fits its 8 cm stroke). The random generators also
/// make objects no parallel-jaw gripper can pinch (a sphere wider than the stroke); a scene
/// around one of those can never be kept, so such a draw is replaced rather than wasting the
/// slot's attempts. The Franka Hand is the gripper the priors were trained with; the UR5e's
/// Robotiq 2F-85 has the wider stroke, so what passes here is graspable by both.
pub fn object_spec(config: &LargeScaleConfig, index: usize) -> ObjectSpec {
    let draw = |k: u64| {
        let parts: &[u64] = if k == 0 {
            &[index as u64]
        } else {
            &[index as u64, k]
        };
        let mut rng = StdRng::seed_from_u64(stream_seed(config.seed, EVAL_OBJECT_STREAM, parts));
        match config.arm {
            ArmKind::Single => random_single_arm(None, &mut rng),
            ArmKind::Dual => random_dual_arm(None, &mut rng),
        }
    };
    (0..OBJECT_REDRAWS)
        .map(draw)
        .find(|spec| graspable(spec, config.seed))
        .unwrap_or_else(|| draw(0))
}

/// Whether a quick antipodal sample finds any grasp on `spec` for the Franka Hand.
fn graspable(spec: &ObjectSpec, seed: u64) -> bool {
    let Ok(object) = Object::from_spec(spec, DEFAULT_DENSITY) else {
        return false;
    };
    let Ok(solid) = SolidObject::new(object.mesh()) else {
        return false;
    };
    let mut rng = StdRng::seed_from_u64(seed);
    let Ok(cloud) = object.sample_surface(&SampleOptions::new(300), &mut rng) else {
        return false;
    };
    let surface: Vec<_> = cloud
        .points()
        .iter()
        .copied()
        .zip(cloud.normals().unwrap_or(&[]).iter().copied())
        .collect();
    !sample_grasps(
        &solid,
        &surface,
        &Gripper::franka_hand(),
        &AntipodalConfig::default(),
        &mut rng,
    )
    .is_empty()
}

/// Object id (mesh file stem) of object `index`.
pub fn object_id(config: &LargeScaleConfig, index: usize) -> String {
    format!("{}_o{index:02}", config.arm.name())
}

/// The scene-file shape of object `index`: the procedural spec itself.
pub fn object_shape(config: &LargeScaleConfig, index: usize) -> ShapeSpec {
    ShapeSpec::Procedural {
        object: object_spec(config, index),
    }
}

fn yaw_pose(xyz: [f64; 3], yaw: f64) -> PoseSpec {
    PoseSpec {
        xyz,
        rpy: Some([0.0, 0.0, yaw]),
        quat_xyzw: None,
    }
}

fn wall(name: &str, axis: Vector3<f64>, distance: f64, height: f64) -> ObstacleSpec {
    const THICK: f64 = 0.04;
    const LENGTH: f64 = 3.0;
    let c = axis * (distance + 0.5 * THICK);
    let size = if axis.x.abs() > 0.5 {
        [THICK, LENGTH, height]
    } else {
        [LENGTH, THICK, height]
    };
    ObstacleSpec {
        name: name.into(),
        pose: PoseSpec::from_xyz([c.x, c.y, 0.5 * height]),
        shape: ShapeSpec::Box {
            size: Some(size),
            half_extents: None,
        },
    }
}

/// Draws one scene layout (not yet checked for feasibility) around `object`.
pub fn draw_layout(
    config: &LargeScaleConfig,
    index: usize,
    object: &Object,
    rng: &mut StdRng,
) -> SceneFile {
    let dual = config.arm == ArmKind::Dual;
    let (lo, hi) = object.aabb();
    // Horizontal radius of the object about its axis, whatever its yaw.
    let r_obj = [lo.x, hi.x, lo.y, hi.y]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        * std::f64::consts::SQRT_2;
    let on_table = rng.random_bool(0.5);
    let (table_h, table_half) = if on_table {
        let h = if dual {
            rng.random_range(0.3..0.6)
        } else {
            rng.random_range(0.3..0.75)
        };
        let m = r_obj / std::f64::consts::SQRT_2;
        (
            h,
            [
                m + rng.random_range(0.05..0.25),
                m + rng.random_range(0.05..0.25),
            ],
        )
    } else {
        (0.0, [0.0, 0.0])
    };
    let object_yaw = rng.random_range(0.0..std::f64::consts::TAU);
    let mut obstacles = vec![ObstacleSpec {
        name: "floor".into(),
        pose: PoseSpec::from_xyz([0.0, 0.0, -0.001]),
        shape: ShapeSpec::Plane { normal: None },
    }];
    if on_table {
        obstacles.push(ObstacleSpec {
            name: "table".into(),
            pose: PoseSpec::from_xyz([0.0, 0.0, table_h - 0.02]),
            shape: ShapeSpec::Box {
                size: Some([2.0 * table_half[0], 2.0 * table_half[1], 0.04]),
                half_extents: None,
            },
        });
    }
    // Bases: outside the object and the table by a base radius, heading toward the object ±20°.
    let phi0 = rng.random_range(0.0..std::f64::consts::TAU);
    let bearings = if dual {
        vec![
            phi0,
            phi0 + std::f64::consts::PI + rng.random_range(-0.5..0.5),
        ]
    } else {
        vec![phi0]
    };
    let names: &[&str] = if dual { &["left", "right"] } else { &["arm"] };
    let mut robots = Vec::new();
    let mut bases = Vec::new();
    for (k, phi) in bearings.iter().enumerate() {
        let (c, s) = (phi.cos(), phi.sin());
        let exit = if on_table {
            (table_half[0] / c.abs().max(1e-9)).min(table_half[1] / s.abs().max(1e-9))
        } else {
            0.0
        };
        let r_min = (r_obj + 0.15).max(exit + 0.12).max(0.3);
        let r = r_min + rng.random_range(0.0..0.35);
        let xy = [r * c, r * s];
        let heading = phi + std::f64::consts::PI + rng.random_range(-0.35..0.35);
        bases.push(Vector3::new(xy[0], xy[1], 0.0));
        robots.push(RobotSpec {
            name: names[k].into(),
            model: Some(config.robot.clone()),
            urdf: None,
            base: yaw_pose([xy[0], xy[1], 0.0], heading),
            ..RobotSpec::default()
        });
    }
    // Walls beyond the object, the table and every base, so none stands between them.
    let height = if dual { 1.5 } else { 1.2 };
    for (name, axis, table_extent) in [
        ("wall_n", Vector3::y(), table_half[1]),
        ("wall_s", -Vector3::y(), table_half[1]),
        ("wall_e", Vector3::x(), table_half[0]),
        ("wall_w", -Vector3::x(), table_half[0]),
    ] {
        if !rng.random_bool(0.5) {
            continue;
        }
        let base_extent = bases
            .iter()
            .map(|b| b.dot(&axis) + 0.15)
            .fold(f64::NEG_INFINITY, f64::max);
        let lower = (r_obj + 0.05).max(table_extent + 0.02).max(base_extent);
        obstacles.push(wall(name, axis, lower + rng.random_range(0.0..0.5), height));
    }
    SceneFile {
        name: None,
        description: None,
        robots,
        obstacles,
        object: SceneObjectSpec {
            name: Some(object_id(config, index)),
            // A 0.1 mm gap keeps resting contact from counting as penetration.
            pose: yaw_pose([0.0, 0.0, table_h + 1e-4], object_yaw),
            shape: object_shape(config, index),
        },
        point_cloud: None,
    }
}

/// Compiles a scene file; `dir` resolves relative file references (there are none in
/// generated scenes).
pub fn load_case(
    id: &str,
    arm: ArmKind,
    file: &SceneFile,
    object: &Object,
    spec: Option<&ObjectSpec>,
    dir: &Path,
) -> Result<EvalScene, EvalError> {
    let scene = Scene::from_spec(file.clone(), id, Some(dir))
        .map_err(|e| EvalError::Scene(e.to_string()))?;
    let object_to_world = scene.object().pose;
    Ok(EvalScene {
        id: id.to_owned(),
        arm,
        scene,
        object: object.clone(),
        object_spec: spec.cloned(),
        object_to_world,
    })
}

/// Counts executable candidates, evaluating in chunks and stopping at the first chunk with one
/// (the check needs existence, not the count). Returns (executable, evaluated).
fn feasibility(
    case: &EvalScene,
    config: &LargeScaleConfig,
    seed: u64,
) -> Result<(usize, usize), EvalError> {
    let options = EvaluatorOptions {
        seed,
        ..EvaluatorOptions::default()
    };
    let evaluator = SceneEvaluator::new(case, &options)?;
    let gripper = evaluator
        .gripper()
        .cloned()
        .ok_or_else(|| EvalError::Scene(format!("scene {}: robot has no gripper", case.id)))?;
    let cands = candidates(case, &gripper, &config.sampler, seed)?;
    let mut evaluated = 0;
    for chunk in cands.chunks(256) {
        evaluated += chunk.len();
        let ok = evaluator
            .outcomes(chunk)
            .iter()
            .filter(|o| o.constraint_satisfying())
            .count();
        if ok > 0 {
            return Ok((ok, evaluated));
        }
    }
    Ok((0, evaluated))
}

/// Generates one scene slot: draws until a feasible layout or `max_attempts`. `None` if no
/// attempt was feasible.
pub fn generate_slot(
    config: &LargeScaleConfig,
    object: usize,
    scene: usize,
    dir: &Path,
) -> Result<Option<(LargeScaleScene, EvalScene)>, EvalError> {
    let spec = object_spec(config, object);
    let solid = Object::from_spec(&spec, DEFAULT_DENSITY)
        .map_err(|e| EvalError::Scene(format!("object {object}: {e}")))?;
    let id = format!("{}_s{scene:03}", object_id(config, object));
    for attempt in 0..config.max_attempts {
        let seed = stream_seed(
            config.seed,
            EVAL_SCENE_STREAM,
            &[object as u64, scene as u64, attempt as u64],
        );
        let mut rng = StdRng::seed_from_u64(seed);
        let mut file = draw_layout(config, object, &solid, &mut rng);
        file.name = Some(id.clone());
        file.description = Some(format!(
            "large-scale {} scene: object {object}, scene {scene}, attempt {attempt}, run seed {}",
            config.arm.name(),
            config.seed
        ));
        // A layout whose object touches a wall is invalid, not infeasible: draw again.
        let Ok(case) = load_case(&id, config.arm, &file, &solid, Some(&spec), dir) else {
            continue;
        };
        let (executable, evaluated) = feasibility(&case, config, seed)?;
        if executable > 0 {
            let kept = LargeScaleScene {
                id: id.clone(),
                object,
                scene,
                attempt,
                object_spec: spec.clone(),
                file,
                executable,
                candidates: evaluated,
            };
            return Ok(Some((kept, case)));
        }
    }
    Ok(None)
}

/// The kept scenes with their evaluation scenes, and the `(object, scene)` slots where no
/// attempt was feasible ([`generate`]).
pub type GeneratedScenes = (Vec<(LargeScaleScene, EvalScene)>, Vec<(usize, usize)>);

/// Generates the kept scenes of `slots` (all of [`LargeScaleConfig::slots`] or a shard of them)
/// in parallel, writes `<dir>/<id>.toml` for each, and returns them in slot order. Slots where no
/// attempt was feasible are returned in the second list as `(object, scene)`.
pub fn generate(
    config: &LargeScaleConfig,
    slots: &[(usize, usize)],
    dir: &Path,
) -> Result<GeneratedScenes, EvalError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let results: Vec<Result<Option<(LargeScaleScene, EvalScene)>, EvalError>> = slots
        .par_iter()
        .map(|&(o, s)| generate_slot(config, o, s, dir))
        .collect();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for (r, slot) in results.into_iter().zip(slots) {
        match r? {
            Some((scene, case)) => {
                let path = dir.join(format!("{}.toml", scene.id));
                let text = scene
                    .file
                    .to_toml_string()
                    .map_err(|e| EvalError::Scene(e.to_string()))?;
                write_atomic(&path, text.as_bytes())?;
                kept.push((scene, case));
            }
            None => dropped.push(*slot),
        }
    }
    Ok((kept, dropped))
}

/// The base pose of robot `k` of a scene file, for tests and reports.
pub fn base_pose(file: &SceneFile, k: usize) -> Option<Isometry3<f64>> {
    file.robots.get(k).map(|r| r.base.to_isometry())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(arm: ArmKind) -> LargeScaleConfig {
        LargeScaleConfig {
            objects: 2,
            scenes_per_object: 2,
            max_attempts: 6,
            sampler: SamplerConfig {
                surface_points: 120,
                ..SamplerConfig::default()
            },
            ..LargeScaleConfig::paper(arm, 5)
        }
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("s2g_eval_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn evaluation_objects_are_not_the_training_objects() {
        let c = LargeScaleConfig::paper(ArmKind::Single, 0);
        // The training run with seed 0 draws object i from SplitMix64(0 ^ i·φ) (data::pipeline).
        let train = |i: u64| {
            let mut z = i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            random_single_arm(None, &mut StdRng::seed_from_u64(z ^ (z >> 31)))
        };
        let training: Vec<ObjectSpec> = (0..200).map(train).collect();
        for i in 0..c.objects {
            assert!(
                !training.contains(&object_spec(&c, i)),
                "object {i} is a training object"
            );
        }
    }

    #[test]
    fn kept_scenes_are_feasible_and_generation_is_reproducible() {
        let c = tiny(ArmKind::Single);
        let (d1, d2) = (tmp("ls1"), tmp("ls2"));
        let (a, dropped) = generate(&c, &c.slots(), &d1).unwrap();
        assert!(!a.is_empty(), "no scene kept (dropped {dropped:?})");
        for (s, case) in &a {
            assert!(s.executable > 0);
            // Re-check feasibility from the file as written to disk, compiled afresh.
            let path = d1.join(format!("{}.toml", s.id));
            let f = SceneFile::load(&path).unwrap();
            assert_eq!(&f, &s.file);
            let reloaded = load_case(&s.id, c.arm, &f, &case.object, None, &d1).unwrap();
            let seed = stream_seed(
                c.seed,
                EVAL_SCENE_STREAM,
                &[s.object as u64, s.scene as u64, s.attempt as u64],
            );
            let (ok, _) = feasibility(&reloaded, &c, seed).unwrap();
            assert!(ok > 0, "{} as written has no executable grasp", s.id);
            assert!(s.file.robots.len() == 1 && s.file.obstacles.len() <= 6);
        }
        // Same seed, other order (a shard of the slots, reversed) → identical scenes.
        let mut rev = c.slots();
        rev.reverse();
        let (b, _) = generate(&c, &rev, &d2).unwrap();
        let mut b: Vec<_> = b.into_iter().map(|(s, _)| s).collect();
        b.reverse();
        let a: Vec<_> = a.into_iter().map(|(s, _)| s).collect();
        assert_eq!(a, b);
        std::fs::remove_dir_all(&d1).ok();
        std::fs::remove_dir_all(&d2).ok();
    }

    #[test]
    fn dual_arm_scenes_have_two_bases_facing_the_object() {
        let c = LargeScaleConfig {
            objects: 1,
            scenes_per_object: 1,
            ..tiny(ArmKind::Dual)
        };
        let spec = object_spec(&c, 0);
        let solid = Object::from_spec(&spec, DEFAULT_DENSITY).unwrap();
        for k in 0..20 {
            let f = draw_layout(&c, 0, &solid, &mut StdRng::seed_from_u64(k));
            assert_eq!(f.robots.len(), 2);
            for r in 0..2 {
                let b = base_pose(&f, r).unwrap();
                let forward = b.rotation * Vector3::x();
                let to_object = -b.translation.vector.normalize();
                // ±20° of heading noise: cos(20°) ≈ 0.94.
                assert!(
                    forward.dot(&to_object) > 0.93,
                    "robot {r} of draw {k} faces away"
                );
            }
        }
    }
}
