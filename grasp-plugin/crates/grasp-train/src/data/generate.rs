//! Per-object dataset generation: antipodal positives, perturbed negatives, labels.
//!
//! For one object: sample its surface, find antipodal grasps, keep at most `max_positives` of
//! them, add `negatives_per_positive` perturbed copies (a small random se(3) move of a positive,
//! which a real dataset needs so the discriminator learns where success ends), and label every
//! grasp by closing the jaws analytically (`labels::close_jaws`) and, when a [`HoldTest`] is
//! given, by physics. Dual-arm objects get pairs of single grasps (`pairs`), labelled by dual
//! force closure and, when given, the two-gripper hold test.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use grasp_core::grasp::antipodal::{AntipodalConfig, SolidObject, sample_grasps};
use grasp_core::grasp::dataset::{
    FORMAT_VERSION, GraspRecord, ObjectDataset, ObjectRecord, PairRecord, pose_to_rows,
};
use grasp_core::grasp::labels::close_jaws;
use grasp_core::grasp::pairs::{PairConfig, sample_pairs};
use grasp_core::grasp::quality::QualityModel;
use grasp_core::object::{Object, ObjectSpec, SampleOptions};
use grasp_core::robot::Gripper;

/// A physics hold test the generator can call (implemented by the physics module).
pub trait HoldTest: Sync {
    /// Whether each single grasp (gripper-base pose in the object frame) holds the object.
    fn hold_single(
        &self,
        object: &Object,
        gripper: &Gripper,
        poses: &[Isometry3<f64>],
    ) -> Vec<bool>;
    /// Whether each pair of grasps holds the object with two grippers.
    fn hold_pairs(
        &self,
        object: &Object,
        gripper: &Gripper,
        pairs: &[[Isometry3<f64>; 2]],
    ) -> Vec<bool>;
}

/// Settings of the generator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorConfig {
    /// Antipodal sampling.
    pub antipodal: AntipodalConfig,
    /// Surface points tried as first contacts. Default 300.
    pub surface_points: usize,
    /// Positive grasps kept per object (a random subset of the antipodal ones). Default 120.
    pub max_positives: usize,
    /// Perturbed negatives per kept positive. Default 1.0.
    pub negatives_per_positive: f64,
    /// Standard deviation of the negatives' translation perturbation (m). Default 0.015: near
    /// enough that some still hold, so the labels are not trivially separable.
    pub negative_translation: f64,
    /// Standard deviation of the negatives' rotation perturbation (rad). Default 0.25.
    pub negative_rotation: f64,
    /// Pairs kept per dual-arm object. Default 150.
    pub max_pairs: usize,
    /// Dual-arm pair sampling.
    pub pairs: PairConfig,
    /// Density of generated objects (kg/m³). Default 500.
    pub density: f64,
    /// Search directions of the ε-quality estimate. Default 600: labels only need the sign and
    /// a rough magnitude, and this dominates the analytic labelling cost otherwise.
    pub quality_directions: usize,
    /// Which procedural objects a run draws. Default [`ObjectDraw::Classic`]; `steer2grasp
    /// data` draws [`ObjectDraw::Families`], what the shipped priors are trained on.
    pub draw: ObjectDraw,
}

/// The population of procedural objects a dataset draws from (`docs/objects.md`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectDraw {
    /// The twelve kinds of the evaluation suites (`random_single_arm` / `random_dual_arm`).
    #[default]
    Classic,
    /// Those kinds and the training families (superquadrics, blobs, extrusions, revolutions,
    /// tools, containers, plates, rods, …: `random_training_single` / `random_training_dual`).
    Families,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            antipodal: AntipodalConfig::default(),
            surface_points: 300,
            max_positives: 120,
            negatives_per_positive: 1.0,
            negative_translation: 0.015,
            negative_rotation: 0.25,
            max_pairs: 150,
            pairs: PairConfig::default(),
            density: 500.0,
            quality_directions: 600,
            draw: ObjectDraw::Classic,
        }
    }
}

/// Why an object could not be turned into data.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The object description or mesh is unusable.
    #[error("object {id}: {message}")]
    Object {
        /// The object's id.
        id: String,
        /// What went wrong.
        message: String,
    },
}

/// A random se(3) move: translation ~ N(0, σ_t² I), rotation Exp(N(0, σ_r² I)), in the object frame.
fn perturb(pose: &Isometry3<f64>, sigma_t: f64, sigma_r: f64, rng: &mut dyn Rng) -> Isometry3<f64> {
    let mut g = || -> f64 { StandardNormal.sample(&mut *rng) };
    let dt = Vector3::new(g(), g(), g()) * sigma_t;
    let dr = Vector3::new(g(), g(), g()) * sigma_r;
    Isometry3::from_parts(Translation3::from(dt), UnitQuaternion::from_scaled_axis(dr)) * pose
}

/// Keeps a random subset of at most `k` items (partial Fisher–Yates), in a seeded order.
fn subset<T: Clone>(items: &[T], k: usize, rng: &mut dyn Rng) -> Vec<T> {
    use rand::RngExt;
    let mut idx: Vec<usize> = (0..items.len()).collect();
    let k = k.min(idx.len());
    for i in 0..k {
        let j = rng.random_range(i..idx.len());
        idx.swap(i, j);
    }
    idx[..k].iter().map(|&i| items[i].clone()).collect()
}

/// The characteristic length that scales torques in the quality: half the bounding-box diagonal.
fn characteristic_length(object: &Object) -> f64 {
    let (lo, hi) = object.aabb();
    (0.5 * (hi - lo).norm()).max(1e-3)
}

/// Generates the dataset of one object. `dual` also builds pairs. Deterministic per `seed`.
pub fn generate_object(
    id: &str,
    spec: &ObjectSpec,
    gripper: &Gripper,
    dual: bool,
    config: &GeneratorConfig,
    hold: Option<&dyn HoldTest>,
    seed: u64,
) -> Result<ObjectDataset, GenerateError> {
    let object = Object::from_spec(spec, config.density).map_err(|e| GenerateError::Object {
        id: id.to_owned(),
        message: e.to_string(),
    })?;
    let source = ObjectSource::Spec(spec);
    generate_from(id, &object, source, gripper, dual, config, hold, seed)
}

/// Like [`generate_object`] for an object loaded from a mesh file (unit scale, metres), which
/// the dataset records as its `mesh_file` so that readers can rebuild it.
#[allow(clippy::too_many_arguments)]
pub fn generate_mesh_object(
    id: &str,
    object: &Object,
    mesh_file: &str,
    gripper: &Gripper,
    dual: bool,
    config: &GeneratorConfig,
    hold: Option<&dyn HoldTest>,
    seed: u64,
) -> Result<ObjectDataset, GenerateError> {
    let source = ObjectSource::MeshFile(mesh_file);
    generate_from(id, object, source, gripper, dual, config, hold, seed)
}

/// What a dataset's object record names as the object's recipe.
enum ObjectSource<'a> {
    Spec(&'a ObjectSpec),
    MeshFile(&'a str),
}

#[allow(clippy::too_many_arguments)]
fn generate_from(
    id: &str,
    object: &Object,
    source: ObjectSource<'_>,
    gripper: &Gripper,
    dual: bool,
    config: &GeneratorConfig,
    hold: Option<&dyn HoldTest>,
    seed: u64,
) -> Result<ObjectDataset, GenerateError> {
    let err = |m: String| GenerateError::Object {
        id: id.to_owned(),
        message: m,
    };
    let solid = SolidObject::new(object.mesh()).map_err(|e| err(e.to_string()))?;
    let mut rng = StdRng::seed_from_u64(seed);
    let cloud = object
        .sample_surface(&SampleOptions::new(config.surface_points.max(1)), &mut rng)
        .map_err(|e| err(e.to_string()))?;
    let normals = cloud.normals().unwrap_or(&[]);
    let surface: Vec<(Point3<f64>, Vector3<f64>)> = cloud
        .points()
        .iter()
        .copied()
        .zip(normals.iter().copied())
        .collect();
    let antipodal = sample_grasps(&solid, &surface, gripper, &config.antipodal, &mut rng);
    let positives = subset(&antipodal, config.max_positives, &mut rng);

    let com = object.center_of_mass();
    let rho = characteristic_length(object);
    let model = QualityModel {
        friction: config.antipodal.friction,
        directions: config.quality_directions,
        ..QualityModel::default()
    };

    let mut poses: Vec<Isometry3<f64>> = positives.iter().map(|g| g.pose).collect();
    let negatives = (config.negatives_per_positive * positives.len() as f64).round() as usize;
    for k in 0..negatives {
        let base = positives[k % positives.len().max(1)].pose;
        poses.push(perturb(
            &base,
            config.negative_translation,
            config.negative_rotation,
            &mut rng,
        ));
    }
    let holds = hold.map(|h| h.hold_single(object, gripper, &poses));
    let grasps: Vec<GraspRecord> = poses
        .iter()
        .enumerate()
        .map(|(i, pose)| {
            let outcome = close_jaws(
                &solid,
                gripper,
                pose,
                &com,
                rho,
                config.antipodal.friction,
                &model,
            );
            let held = holds.as_ref().map(|h| h[i]);
            GraspRecord {
                pose: pose_to_rows(pose),
                width: outcome.width,
                quality: outcome.quality,
                hold: held,
                success: held.unwrap_or_else(|| outcome.success()),
            }
        })
        .collect();

    let mut pair_records = Vec::new();
    if dual {
        let pairs = sample_pairs(
            &antipodal,
            gripper,
            &com,
            rho,
            &model,
            &config.pairs,
            &mut rng,
        );
        let pairs = subset(&pairs, config.max_pairs, &mut rng);
        let poses: Vec<[Isometry3<f64>; 2]> = pairs
            .iter()
            .map(|p| [p.grasps[0].pose, p.grasps[1].pose])
            .collect();
        let holds = hold.map(|h| h.hold_pairs(object, gripper, &poses));
        pair_records = pairs
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let held = holds.as_ref().map(|h| h[i]);
                PairRecord {
                    poses: [
                        pose_to_rows(&p.grasps[0].pose),
                        pose_to_rows(&p.grasps[1].pose),
                    ],
                    widths: [p.grasps[0].width, p.grasps[1].width],
                    quality: p.quality,
                    hold: held,
                    success: held.unwrap_or_else(|| p.force_closure()),
                }
            })
            .collect();
    }

    Ok(ObjectDataset {
        format_version: FORMAT_VERSION,
        object: ObjectRecord {
            id: id.to_owned(),
            spec: match source {
                ObjectSource::Spec(spec) => Some(spec.clone()),
                ObjectSource::MeshFile(_) => None,
            },
            mesh_file: match source {
                ObjectSource::Spec(_) => None,
                ObjectSource::MeshFile(file) => Some(file.to_owned()),
            },
            scale: 1.0,
            density: config.density,
            mass: object.mass(),
            center_of_mass: [com.x, com.y, com.z],
        },
        gripper: gripper.name.clone(),
        grasps,
        pairs: pair_records,
        generator: serde_json::json!({ "seed": seed, "config": config, "physics": hold.is_some() }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::object::{BoxParams, random_dual_arm, random_single_arm};

    #[test]
    fn a_box_gets_labelled_positives_and_negatives_deterministically() {
        let spec = ObjectSpec::Box(BoxParams {
            size: [0.06, 0.05, 0.12],
        });
        let g = Gripper::franka_hand();
        let cfg = GeneratorConfig {
            max_positives: 40,
            ..GeneratorConfig::default()
        };
        let a = generate_object("box", &spec, &g, false, &cfg, None, 3).unwrap();
        let b = generate_object("box", &spec, &g, false, &cfg, None, 3).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.grasps.len(), 80);
        // Antipodal positives re-close successfully; most perturbed copies do not.
        let first: Vec<bool> = a.grasps[..40].iter().map(|g| g.success).collect();
        let second: Vec<bool> = a.grasps[40..].iter().map(|g| g.success).collect();
        let rate = |v: &[bool]| v.iter().filter(|x| **x).count() as f64 / v.len() as f64;
        eprintln!(
            "analytic success: positives {:.2}, perturbed {:.2}",
            rate(&first),
            rate(&second)
        );
        assert!(rate(&first) > 0.9, "positives {:.2}", rate(&first));
        assert!(
            rate(&second) < rate(&first) - 0.2,
            "negatives {:.2}",
            rate(&second)
        );
    }

    #[test]
    fn random_objects_of_both_scales_produce_data() {
        let mut rng = StdRng::seed_from_u64(5);
        let g = Gripper::franka_hand();
        let cfg = GeneratorConfig {
            max_positives: 20,
            max_pairs: 20,
            ..GeneratorConfig::default()
        };
        for i in 0..4 {
            let spec = random_single_arm(None, &mut rng);
            let d = generate_object(&format!("s{i}"), &spec, &g, false, &cfg, None, i).unwrap();
            assert!(d.pairs.is_empty());
            assert!(d.grasps.iter().all(|r| r.quality.is_finite()));
        }
        let spec = random_dual_arm(Some(grasp_core::object::DualArmKind::Tray), &mut rng);
        let d = generate_object("tray", &spec, &g, true, &cfg, None, 9).unwrap();
        assert!(!d.pairs.is_empty(), "a tray's rims give pairs");
    }
}
