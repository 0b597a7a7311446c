//! `steer2grasp-lab prior-quality`: the figures of the learned priors on held-out objects.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand::rngs::StdRng;

use grasp_core::grasp::dataset::{GraspRecord, ObjectDataset, pose_to_rows};
use grasp_core::robot::Gripper;
use grasp_eval::error::write_atomic;
use grasp_lab::prior_quality::{dual_arm_quality, require_dataset_arm, single_arm_quality};
use grasp_physics::{HoldConfig, HoldObject, hold_test_batch, hold_test_batch_dual};
use grasp_priors::{DagDiffPrior, Discriminator, EpsNet, GraspGenPrior, ScoreNet, Weights};
use grasp_train::data::pipeline::ArmKind;
use grasp_train::data::training_set::{LoadedObject, Split, load_folder};

/// Arguments of `steer2grasp-lab prior-quality`.
#[derive(Args)]
pub struct QualityArgs {
    /// Single-arm dataset folder (its `val` objects are used); leave out to skip the single-arm measures.
    #[arg(long)]
    single: Option<PathBuf>,
    /// Dual-arm dataset folder (its `val` objects are used); leave out to skip the dual-arm measures.
    #[arg(long)]
    dual: Option<PathBuf>,
    /// A folder of mesh files (.stl, .obj, .ply, .glb, .gltf; metres) to measure the single-arm
    /// prior on instead of --single: its ground truth is generated into OUT/objects_dir_data
    /// first (physics on), and all its objects are used.
    #[arg(long, value_name = "DIR", conflicts_with = "single")]
    objects_dir: Option<PathBuf>,
    /// Output folder: prior_quality.json and pictures.
    #[arg(long, default_value = "prior_quality")]
    out: PathBuf,
    /// Single-arm samples per object (coverage).
    #[arg(long, default_value_t = 200)]
    samples: usize,
    /// Of those, how many go through the physics hold test.
    #[arg(long, default_value_t = 50)]
    hold_samples: usize,
    /// Dual-arm pairs sampled (and hold-tested) per object.
    #[arg(long, default_value_t = 50)]
    dual_samples: usize,
    /// Surface points per object cloud.
    #[arg(long, default_value_t = 2048)]
    cloud_points: usize,
    /// GraspGen ε-network weights (default: shipped).
    #[arg(long)]
    graspgen_weights: Option<PathBuf>,
    /// Discriminator weights (default: shipped).
    #[arg(long)]
    discriminator_weights: Option<PathBuf>,
    /// DAGDiff score-network weights (default: shipped).
    #[arg(long)]
    dagdiff_weights: Option<PathBuf>,
    /// Seed of clouds and samples.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Measure on the training objects instead of the held-out ones (a prior that fails there
    /// too is under-fitted, not failing to generalise).
    #[arg(long)]
    on_training_objects: bool,
}

/// Runs `steer2grasp-lab prior-quality`.
pub fn exec(args: &QualityArgs) -> Result<(), String> {
    let split = if args.on_training_objects {
        Split::Train
    } else {
        Split::Validation
    };
    let which = if args.on_training_objects {
        "training"
    } else {
        "held-out"
    };
    if args.single.is_none() && args.dual.is_none() && args.objects_dir.is_none() {
        return Err(
            "nothing to measure: give --single DIR (or --objects-dir DIR), --dual DIR or both"
                .into(),
        );
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let gripper = Gripper::franka_hand();
    let (single, single_split) = match &args.objects_dir {
        Some(dir) => (
            Some(super::objects_dir::dataset_of_folder(
                dir, &args.out, &gripper,
            )?),
            Split::All,
        ),
        None => (args.single.clone(), split),
    };
    let mut report = serde_json::Map::new();
    if let Some(dir) = &single {
        require_dataset_arm(dir, ArmKind::Single, "--single")?;
    }
    if let Some(dir) = &args.dual {
        require_dataset_arm(dir, ArmKind::Dual, "--dual")?;
    }
    if let Some(dir) = &single {
        let started = Instant::now();
        let objects = load_folder(dir, single_split, args.cloud_points, args.seed)
            .map_err(|e| e.to_string())?;
        let (net, config) = Weights::from_option(args.graspgen_weights.as_deref())
            .load::<EpsNet>()
            .map_err(|e| e.to_string())?;
        let (disc, dconfig) = Weights::from_option(args.discriminator_weights.as_deref())
            .load::<Discriminator>()
            .map_err(|e| e.to_string())?;
        let q = single_arm_quality(
            &objects,
            &net,
            &config,
            &disc,
            &dconfig,
            &gripper,
            args.samples,
            args.hold_samples,
            args.seed,
        )
        .map_err(|e| e.to_string())?;
        println!(
            "single arm, {} {which} objects: hold {:.1} % of {} samples on the {} with a known grasp ({:.1} % on all), oracle {:.1} %, oracle at the last step only {:.1} %; coverage {:.1} % of {} positives, discriminator AUC {:.3} on {} grasps ({:.0} s)",
            q.objects,
            100.0 * q.hold_rate,
            q.graspable_objects * q.hold_tested_per_object,
            q.graspable_objects,
            100.0 * q.hold_rate_all_objects,
            100.0 * q.oracle_hold_rate,
            100.0 * q.oracle_last_step_hold_rate,
            100.0 * q.coverage,
            q.positives,
            q.auc,
            q.labelled,
            started.elapsed().as_secs_f64()
        );
        if let Some(o) = objects
            .iter()
            .max_by_key(|o| o.grasps.labels.iter().filter(|l| **l).count())
        {
            let prior =
                GraspGenPrior::new(&net, &config, &o.grasps.cloud).map_err(|e| e.to_string())?;
            let poses: Vec<Isometry3<f64>> = prior
                .sample(40, &mut StdRng::seed_from_u64(args.seed))
                .iter()
                .map(|g| g.to_isometry())
                .collect();
            let held = hold_labels(o, &poses, None, &gripper);
            picture(
                o,
                &poses,
                &held,
                &gripper,
                &args.out.join("single_samples.png"),
            )?;
        }
        report.insert(
            "single_arm".into(),
            serde_json::to_value(&q).map_err(|e| e.to_string())?,
        );
    }
    if let Some(dir) = &args.dual {
        let started = Instant::now();
        let objects =
            load_folder(dir, split, args.cloud_points, args.seed).map_err(|e| e.to_string())?;
        let (net, config) = Weights::from_option(args.dagdiff_weights.as_deref())
            .load::<ScoreNet>()
            .map_err(|e| e.to_string())?;
        let q = dual_arm_quality(
            &objects,
            &net,
            &config,
            &gripper,
            args.dual_samples,
            args.seed,
        )
        .map_err(|e| e.to_string())?;
        println!(
            "dual arm, {} {which} objects: hold {:.1} % of {} pairs on the {} with a known pair ({:.1} % on all), oracle {:.1} %; {:.1} modes (≥ 5 % of samples) and {:.1} distinct holding modes per object ({:.0} s)",
            q.objects,
            100.0 * q.hold_rate,
            q.graspable_objects * q.samples_per_object,
            q.graspable_objects,
            100.0 * q.hold_rate_all_objects,
            100.0 * q.oracle_hold_rate,
            q.mean_modes,
            q.mean_holding_modes,
            started.elapsed().as_secs_f64()
        );
        if let Some(o) = objects.iter().max_by_key(|o| o.grasps.pairs.len()) {
            let prior =
                DagDiffPrior::new(&net, &config, &o.grasps.cloud).map_err(|e| e.to_string())?;
            let pairs = prior.sample(12, &mut StdRng::seed_from_u64(args.seed));
            let isos: Vec<[Isometry3<f64>; 2]> = pairs
                .iter()
                .map(|[a, b]| [a.to_isometry(), b.to_isometry()])
                .collect();
            let held = hold_labels(o, &[], Some(&isos), &gripper);
            let poses: Vec<Isometry3<f64>> = isos.iter().flatten().copied().collect();
            let labels: Vec<bool> = held.iter().flat_map(|h| [*h, *h]).collect();
            picture(
                o,
                &poses,
                &labels,
                &gripper,
                &args.out.join("dual_samples.png"),
            )?;
        }
        report.insert(
            "dual_arm".into(),
            serde_json::to_value(&q).map_err(|e| e.to_string())?,
        );
    }
    let path = args.out.join("prior_quality.json");
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
    println!("wrote {}", path.display());
    Ok(())
}

fn hold_labels(
    o: &LoadedObject,
    poses: &[Isometry3<f64>],
    pairs: Option<&[[Isometry3<f64>; 2]]>,
    gripper: &Gripper,
) -> Vec<bool> {
    let Ok(body) =
        HoldObject::from_object(&o.object, o.object.mass(), Some(o.object.center_of_mass()))
    else {
        return vec![false; pairs.map_or(poses.len(), |p| p.len())];
    };
    let cfg = HoldConfig::default();
    let results = match pairs {
        Some(p) => hold_test_batch_dual(&body, [gripper, gripper], p, &cfg),
        None => hold_test_batch(&body, gripper, poses, &cfg),
    };
    results
        .into_iter()
        .map(|r| r.is_ok_and(|h| h.success))
        .collect()
}

/// The object's cloud and the samples, green where the hold test passed (the dataset picture).
fn picture(
    o: &LoadedObject,
    poses: &[Isometry3<f64>],
    held: &[bool],
    gripper: &Gripper,
    path: &std::path::Path,
) -> Result<(), String> {
    let mut data = ObjectDataset::load(&o.file).map_err(|e| e.to_string())?;
    data.grasps = poses
        .iter()
        .zip(held)
        .map(|(p, h)| GraspRecord {
            pose: pose_to_rows(p),
            width: 0.0,
            quality: 0.0,
            hold: Some(*h),
            success: *h,
        })
        .collect();
    let points: Vec<nalgebra::Point3<f64>> = o
        .grasps
        .cloud
        .iter()
        .map(|p| nalgebra::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .collect();
    grasp_viz::data_picture::draw_grasps(&data, &points, gripper, path)?;
    println!("wrote {}", path.display());
    Ok(())
}
