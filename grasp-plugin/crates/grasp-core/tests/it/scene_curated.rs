//! Every curated scene (paper Sec. V-B) is hard but feasible: among antipodal grasps (single
//! arm) or grasp pairs (dual arm) sampled on the scene object, at least one is reachable and
//! collision-free with the scene's own robot(s), and a clear fraction is not.
//!
//! Run with `--nocapture` to see the per-scene feasible fractions (the table in
//! `docs/scenes.md` comes from this output).

use grasp_core::grasp::antipodal::{AntipodalConfig, AntipodalGrasp, SolidObject, sample_grasps};
use grasp_core::grasp::pairs::{PairConfig, sample_pairs};
use grasp_core::grasp::quality::QualityModel;
use grasp_core::object::{DEFAULT_DENSITY, Object, SampleOptions};
use grasp_core::reward::{
    ArmPlacement, DualArmEvaluator, DualPlacement, EvaluatorOptions, SingleArmEvaluator,
    robot_for_placement,
};
use grasp_core::scene::builtin::{self, Arms, CuratedScene};
use grasp_core::scene::{ObjectGeometry, Scene};
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;

/// Candidates evaluated per scene: enough for a fraction to within a few percent.
const SINGLES: usize = 400;
const PAIRS: usize = 300;
/// At least this fraction must be infeasible, or the obstacles exclude too little.
const MIN_INFEASIBLE: f64 = 0.3;

/// Object-frame antipodal grasps on the scene object with the scene robot's gripper.
fn object_grasps(scene: &Scene, seed: u64) -> (Object, Vec<AntipodalGrasp>) {
    let ObjectGeometry::Procedural { spec, .. } = &scene.object().geometry else {
        panic!("curated scenes use procedural objects");
    };
    let object = Object::from_spec(spec, DEFAULT_DENSITY).unwrap();
    let robot = robot_for_placement(&scene.robots()[0]).unwrap();
    let gripper = robot.gripper().expect("built-in robots have a gripper");
    let mut rng = StdRng::seed_from_u64(seed);
    let cloud = object
        .sample_surface(&SampleOptions::new(1500), &mut rng)
        .unwrap();
    let surface: Vec<_> = cloud
        .points()
        .iter()
        .copied()
        .zip(cloud.normals().unwrap().iter().copied())
        .collect();
    let solid = SolidObject::new(object.mesh()).unwrap();
    let mut grasps = sample_grasps(
        &solid,
        &surface,
        gripper,
        &AntipodalConfig::default(),
        &mut rng,
    );
    grasps.shuffle(&mut rng);
    (object, grasps)
}

/// `(feasible, evaluated, a feasible candidate exists)` for one curated scene.
fn feasibility(c: &CuratedScene) -> (usize, usize, bool) {
    let scene = c.load().unwrap();
    let world = scene.object().pose;
    let (object, grasps) = object_grasps(&scene, 11);
    let options = EvaluatorOptions::default();
    match c.arms {
        Arms::Single => {
            let ev = SingleArmEvaluator::from_scene(&scene, ArmPlacement::Only, &options).unwrap();
            let poses: Vec<Isometry3<f64>> = grasps
                .iter()
                .take(SINGLES)
                .map(|g| world * g.pose)
                .collect();
            assert!(
                poses.len() >= 100,
                "{}: only {} grasps",
                c.name,
                poses.len()
            );
            // Feasible in reality: the final (exact) verdicts, not the conservative spheres.
            let e = ev.evaluate_final(&poses);
            let feasible = e.iter().filter(|g| g.verdicts.feasible).count();
            // `CURATED_DEBUG=1 cargo test -p grasp-core --test it scene_curated -- --nocapture`: which verdict fails.
            if std::env::var("CURATED_DEBUG").is_ok() {
                let count = |f: &dyn Fn(&grasp_core::reward::Verdicts) -> bool| {
                    e.iter().filter(|g| f(&g.verdicts)).count()
                };
                println!(
                    "{}: reach {} env {} self {} obj {} reach&env {} reach&env&self {}",
                    c.name,
                    count(&|v| v.reachable),
                    count(&|v| v.collision_free_env),
                    count(&|v| v.collision_free_self),
                    count(&|v| v.collision_free_object),
                    count(&|v| v.reachable && v.collision_free_env),
                    count(&|v| v.reachable && v.collision_free_env && v.collision_free_self)
                );
            }
            (feasible, e.len(), feasible > 0)
        }
        Arms::Dual => {
            let ev = DualArmEvaluator::from_scene(&scene, DualPlacement::Scene, &options).unwrap();
            let robot = robot_for_placement(&scene.robots()[0]).unwrap();
            let gripper = robot.gripper().unwrap();
            let (lo, hi) = object.aabb();
            let rho = 0.5 * (hi - lo).amax();
            let mut rng = StdRng::seed_from_u64(12);
            let pairs = sample_pairs(
                &grasps,
                gripper,
                &object.center_of_mass(),
                rho,
                &QualityModel::default(),
                &PairConfig {
                    attempts: PAIRS * 3,
                    ..PairConfig::default()
                },
                &mut rng,
            );
            let world_pairs: Vec<[Isometry3<f64>; 2]> = pairs
                .iter()
                .take(PAIRS)
                .map(|p| [world * p.grasps[0].pose, world * p.grasps[1].pose])
                .collect();
            assert!(
                world_pairs.len() >= 100,
                "{}: only {} pairs",
                c.name,
                world_pairs.len()
            );
            let e = ev.evaluate_final(&world_pairs);
            let feasible = e.iter().filter(|d| d.feasible).count();
            if feasible == 0 {
                // Random pairs mostly put both grasps on one side; before declaring the scene
                // infeasible, pair grasps each arm can execute alone.
                if let Some(pair) = targeted_pair(&scene, &ev, &grasps, &world) {
                    println!(
                        "{}: no random pair feasible; feasible pair {pair:?}",
                        c.name
                    );
                    return (0, e.len(), true);
                }
            }
            (feasible, e.len(), feasible > 0)
        }
    }
}

/// A feasible pair built from grasps that each arm can execute on its own, if there is one.
fn targeted_pair(
    scene: &Scene,
    ev: &DualArmEvaluator,
    grasps: &[AntipodalGrasp],
    world: &Isometry3<f64>,
) -> Option<[Isometry3<f64>; 2]> {
    let poses: Vec<Isometry3<f64>> = grasps
        .iter()
        .take(SINGLES)
        .map(|g| world * g.pose)
        .collect();
    let per_arm: Vec<Vec<Isometry3<f64>>> = (0..2)
        .map(|k| {
            let single = SingleArmEvaluator::from_scene(
                scene,
                ArmPlacement::Index(k),
                &EvaluatorOptions::default(),
            )
            .unwrap();
            single
                .evaluate(&poses)
                .iter()
                .zip(&poses)
                .filter(|(e, _)| e.verdicts.feasible)
                .map(|(_, p)| *p)
                .take(30)
                .collect()
        })
        .collect();
    let candidates: Vec<[Isometry3<f64>; 2]> = per_arm[0]
        .iter()
        .flat_map(|a| per_arm[1].iter().map(move |b| [*a, *b]))
        .collect();
    let e = ev.evaluate(&candidates);
    e.iter()
        .zip(&candidates)
        .find(|(d, _)| d.feasible)
        .map(|(_, p)| *p)
}

#[test]
fn every_curated_scene_is_hard_but_feasible() {
    let mut failures = Vec::new();
    println!("| scene | arms | robot | feasible / evaluated | fraction |");
    println!("| --- | --- | --- | --- | --- |");
    for c in builtin::CURATED {
        let (ok, n, exists) = feasibility(c);
        let frac = ok as f64 / n as f64;
        println!(
            "| `{}` ({} {}) | {:?} | {} | {ok} / {n} | {:.1}% |",
            c.name,
            c.label,
            c.title,
            c.arms,
            c.robot,
            100.0 * frac
        );
        if !exists {
            failures.push(format!("{}: no feasible candidate among {n}", c.name));
        }
        if 1.0 - frac < MIN_INFEASIBLE {
            failures.push(format!(
                "{}: {:.0}% feasible, the obstacles exclude too little",
                c.name,
                100.0 * frac
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
