//! Antipodal grasp candidates on a scene's object (`data::antipodal`, pairs from
//! `data::pairs`), transformed to the world and evaluated in the scene with the reward module.
//! Serves two purposes: the exhaustive feasibility check that decides whether a random scene
//! is kept (an analytic sampler knows nothing of the scene, so if none of its many candidates
//! is executable the scene probably has no executable grasp), and the sampling baseline runner.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use super::case::EvalScene;
use super::error::EvalError;
use super::outcome::{CollisionFlags, GraspOutcome};
use grasp_core::grasp::antipodal::{AntipodalConfig, SolidObject, sample_grasps};
use grasp_core::grasp::pairs::{PairConfig, sample_pairs};
use grasp_core::grasp::quality::{QualityModel, grasp_quality};
use grasp_core::object::SampleOptions;
use grasp_core::reward::{
    ArmPlacement, DualArmEvaluator, DualPlacement, EvaluatorOptions, GraspEvaluation,
    SingleArmEvaluator,
};
use grasp_core::robot::Gripper;
use grasp_train::data::pipeline::ArmKind;

/// Settings of the candidate sampler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SamplerConfig {
    /// Surface points tried as first contacts (one ray each). Default 400.
    pub surface_points: usize,
    /// Antipodal test and approach settings.
    pub antipodal: AntipodalConfig,
    /// Pair settings (dual arm). The default separation is relative to the object, see
    /// [`candidates`].
    pub pairs: PairConfig,
}

impl Default for SamplerConfig {
    fn default() -> Self {
        SamplerConfig {
            surface_points: 400,
            antipodal: AntipodalConfig::default(),
            pairs: PairConfig {
                min_separation: 0.2,
                attempts: 2000,
            },
        }
    }
}

/// One candidate grasp (one pose) or pair (two poses), poses in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Gripper poses in the world, one per arm.
    pub poses: Vec<Isometry3<f64>>,
    /// ε-quality of the contacts about the centre of mass (the analytic quality score).
    pub quality: f64,
}

/// Antipodal candidates on the scene's object for `gripper`, deterministic per `seed`.
/// Dual arm: pairs at least `min(config.pairs.min_separation, 0.4 · longest object edge)` apart,
/// so that small dual-arm objects still give pairs.
pub fn candidates(
    case: &EvalScene,
    gripper: &Gripper,
    config: &SamplerConfig,
    seed: u64,
) -> Result<Vec<Candidate>, EvalError> {
    let err = |m: String| EvalError::Scene(format!("scene {}: {m}", case.id));
    let object = &case.object;
    let solid = SolidObject::new(object.mesh()).map_err(|e| err(e.to_string()))?;
    let mut rng = StdRng::seed_from_u64(seed);
    let cloud = object
        .sample_surface(&SampleOptions::new(config.surface_points.max(1)), &mut rng)
        .map_err(|e| err(e.to_string()))?;
    let surface: Vec<(Point3<f64>, Vector3<f64>)> = cloud
        .points()
        .iter()
        .copied()
        .zip(cloud.normals().unwrap_or(&[]).iter().copied())
        .collect();
    let singles = sample_grasps(&solid, &surface, gripper, &config.antipodal, &mut rng);
    let com = object.center_of_mass();
    let (lo, hi) = object.aabb();
    let rho = (0.5 * (hi - lo).norm()).max(1e-3);
    let model = QualityModel {
        friction: config.antipodal.friction,
        ..QualityModel::default()
    };
    let to_world = |p: &Isometry3<f64>| case.object_to_world * p;
    Ok(match case.arm {
        ArmKind::Single => singles
            .iter()
            .map(|g| Candidate {
                poses: vec![to_world(&g.pose)],
                quality: grasp_quality(&g.contacts, &com, rho, &model),
            })
            .collect(),
        ArmKind::Dual => {
            let longest = (hi - lo).max();
            let pc = PairConfig {
                min_separation: config.pairs.min_separation.min(0.4 * longest),
                ..config.pairs
            };
            sample_pairs(&singles, gripper, &com, rho, &model, &pc, &mut rng)
                .into_iter()
                .map(|p| Candidate {
                    poses: vec![to_world(&p.grasps[0].pose), to_world(&p.grasps[1].pose)],
                    quality: p.quality,
                })
                .collect()
        }
    })
}

/// The scene's reward evaluator, single or dual arm.
// One evaluator is built per scene and lives as long as the run: boxing the larger variant
// would save nothing worth an indirection.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum SceneEvaluator {
    /// One arm (the scene's only placement).
    Single(SingleArmEvaluator),
    /// Two arms (the scene's two placements).
    Dual(DualArmEvaluator),
}

fn single_flags(e: &GraspEvaluation) -> CollisionFlags {
    CollisionFlags {
        env: !e.verdicts.collision_free_env,
        object: !e.verdicts.collision_free_object,
        self_collision: !e.verdicts.collision_free_self,
        inter_arm: false,
    }
}

fn pose7(p: &Isometry3<f64>) -> [f64; 7] {
    let t = p.translation.vector;
    let q = p.rotation.coords; // nalgebra stores [i, j, k, w]
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

impl SceneEvaluator {
    /// Builds the evaluator for the scene's placements.
    pub fn new(case: &EvalScene, options: &EvaluatorOptions) -> Result<Self, EvalError> {
        let err = |e: grasp_core::reward::RewardError| {
            EvalError::Scene(format!("scene {}: evaluator: {e}", case.id))
        };
        Ok(match case.arm {
            ArmKind::Single => SceneEvaluator::Single(
                SingleArmEvaluator::from_scene(&case.scene, ArmPlacement::Only, options)
                    .map_err(err)?,
            ),
            ArmKind::Dual => SceneEvaluator::Dual(
                DualArmEvaluator::from_scene(&case.scene, DualPlacement::Scene, options)
                    .map_err(err)?,
            ),
        })
    }

    /// The gripper of (the first) robot.
    pub fn gripper(&self) -> Option<&Gripper> {
        match self {
            SceneEvaluator::Single(e) => e.robot().gripper(),
            SceneEvaluator::Dual(e) => e.robot(0).gripper(),
        }
    }

    /// Evaluates candidates: reachability, collision flags and the reward as feasibility score;
    /// `hold` is left `None` (see [`super::hold::HoldOracle`]).
    pub fn outcomes(&self, candidates: &[Candidate]) -> Vec<GraspOutcome> {
        match self {
            SceneEvaluator::Single(e) => {
                let poses: Vec<_> = candidates.iter().map(|c| c.poses[0]).collect();
                e.evaluate_final(&poses)
                    .iter()
                    .zip(candidates)
                    .map(|(ev, c)| GraspOutcome {
                        reachable: ev.verdicts.reachable,
                        collisions: single_flags(ev),
                        quality: c.quality,
                        feasibility: ev.reward,
                        hold: None,
                        poses: c.poses.iter().map(pose7).collect(),
                    })
                    .collect()
            }
            SceneEvaluator::Dual(e) => {
                let pairs: Vec<_> = candidates
                    .iter()
                    .map(|c| [c.poses[0], c.poses[1]])
                    .collect();
                e.evaluate_final(&pairs)
                    .iter()
                    .zip(candidates)
                    .map(|(ev, c)| {
                        let [a, b] = [single_flags(&ev.arms[0]), single_flags(&ev.arms[1])];
                        GraspOutcome {
                            reachable: ev.arms[0].verdicts.reachable
                                && ev.arms[1].verdicts.reachable,
                            collisions: CollisionFlags {
                                env: a.env || b.env,
                                object: a.object || b.object,
                                self_collision: a.self_collision || b.self_collision,
                                inter_arm: !ev.collision_free_inter,
                            },
                            quality: c.quality,
                            feasibility: ev.reward,
                            hold: None,
                            poses: c.poses.iter().map(pose7).collect(),
                        }
                    })
                    .collect()
            }
        }
    }
}
