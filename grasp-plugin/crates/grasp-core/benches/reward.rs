//! Reward benchmarks: the full single-arm reward (multi-start IK + d_env + d_obj + d_self +
//! verdicts) for 50 grasps in a scene with 4 walls, a table and a 2,048-point cloud (target
//! < 10 ms), and the dual-arm reward for 100 pairs in the former `dual_arm_box` scene (two UR5e,
//! `tests/scenes/legacy_dual_arm_box.toml`) with a 2,048-point cloud (target < 40 ms), with the
//! default early-out assignment and with the exhaustive one. Each also runs with
//! `IkChoice::Residual` (the configuration choice before the clearance-aware one).
//!
//! Grasps are tool poses of random joint configurations whose tool lands near the object, so
//! they are reachable by construction (as a diffusion prior's grasps mostly are) while their
//! collision status varies.
//!
//! Run: `cargo bench -p grasp-core --features bench --bench reward -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::reward::{
    ArmPlacement, CloudSource, DualArmEvaluator, DualPlacement, EvaluatorOptions, IkChoice,
    SingleArmEvaluator,
};
use grasp_core::robot::{Robot, builtin};
use grasp_core::scene::Scene;
use nalgebra::{Isometry3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use smc_core::Potential;

const WALLED_TABLE: &str = r#"
name = "walled_table"
[[robots]]
name = "arm"
model = "panda"
base = { xyz = [0.0, 0.0, 0.0] }

[[obstacles]]
name = "table"
pose = { xyz = [0.6, 0.0, 0.2] }
shape = { type = "box", size = [0.6, 0.9, 0.4] }
[[obstacles]]
name = "north"
pose = { xyz = [1.15, 0.0, 1.0] }
shape = { type = "box", size = [0.05, 2.4, 2.0] }
[[obstacles]]
name = "south"
pose = { xyz = [-0.55, 0.0, 1.0] }
shape = { type = "box", size = [0.05, 2.4, 2.0] }
[[obstacles]]
name = "east"
pose = { xyz = [0.3, 0.75, 1.0] }
shape = { type = "box", size = [1.7, 0.05, 2.0] }
[[obstacles]]
name = "west"
pose = { xyz = [0.3, -0.75, 1.0] }
shape = { type = "box", size = [1.7, 0.05, 2.0] }

[object]
name = "box"
pose = { xyz = [0.55, 0.0, 0.46] }
shape = { type = "box", size = [0.06, 0.06, 0.12] }
"#;

/// Tool poses of random configurations whose tool origin lies within `radius` of `target` and
/// above `min_z`.
fn grasps_near(
    robot: &Robot,
    base: &Isometry3<f64>,
    target: Vector3<f64>,
    radius: f64,
    min_z: f64,
    n: usize,
    seed: u64,
) -> Vec<Isometry3<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let q: Vec<f64> = robot
            .chain()
            .variables()
            .iter()
            .map(|v| {
                let (lo, hi) = v.sampling_range();
                rng.random_range(lo..hi)
            })
            .collect();
        let Ok(p) = robot.fk_tool(base, &q) else {
            continue;
        };
        let t = p.translation.vector;
        if (t - target).norm() < radius && t.z > min_z {
            out.push(p);
        }
    }
    out
}

fn options() -> EvaluatorOptions {
    EvaluatorOptions {
        cloud: CloudSource::Sampled { points: 2048 },
        ..Default::default()
    }
}

fn single(c: &mut Criterion) {
    let scene = Scene::from_toml_str(WALLED_TABLE, "walled_table", None).expect("bench scene");
    let ev = SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &options())
        .expect("evaluator");
    let grasps = grasps_near(
        ev.robot(),
        ev.base(),
        Vector3::new(0.55, 0.0, 0.46),
        0.25,
        0.45,
        50,
        1,
    );
    let e = ev.evaluate(&grasps);
    let count =
        |f: fn(&grasp_core::reward::GraspEvaluation) -> bool| e.iter().filter(|g| f(g)).count();
    println!(
        "single: {} grasps, cloud {} points, reachable {}, env-free {}, feasible {}",
        grasps.len(),
        ev.cloud_len(),
        count(|g| g.verdicts.reachable),
        count(|g| g.verdicts.collision_free_env),
        count(|g| g.verdicts.feasible)
    );
    c.bench_function("reward/single_arm_evaluate_50", |b| {
        b.iter(|| black_box(ev.evaluate(black_box(&grasps))))
    });
    let residual = SingleArmEvaluator::new(
        builtin::panda(),
        &scene,
        ArmPlacement::Only,
        &EvaluatorOptions {
            ik_choice: IkChoice::Residual,
            ..options()
        },
    )
    .expect("evaluator");
    let r = residual.evaluate(&grasps);
    println!(
        "single (IkChoice::Residual): env-free {}, feasible {}",
        r.iter().filter(|g| g.verdicts.collision_free_env).count(),
        r.iter().filter(|g| g.verdicts.feasible).count()
    );
    c.bench_function("reward/single_arm_evaluate_50_residual_choice", |b| {
        b.iter(|| black_box(residual.evaluate(black_box(&grasps))))
    });
    let mut out = vec![0.0; grasps.len()];
    c.bench_function("reward/single_arm_potential_50", |b| {
        b.iter(|| {
            Potential::<Isometry3<f64>>::reward(&ev, black_box(&grasps), &mut out);
            black_box(&out);
        })
    });
}

fn dual(c: &mut Criterion) {
    // The scene the dual-arm figures in docs/rewards.md were measured on (two UR5e across a
    // table; the built-in `dual_arm_box` is now the curated two-Panda Box scene).
    let scene = Scene::from_toml_str(
        include_str!("../tests/it/scenes/legacy_dual_arm_box.toml"),
        "legacy_dual_arm_box",
        None,
    )
    .expect("bench scene");
    let ev =
        DualArmEvaluator::from_scene(&scene, DualPlacement::Scene, &options()).expect("evaluator");
    let tote = Vector3::new(0.6, 0.0, 0.6);
    let a = grasps_near(
        ev.robot(0),
        ev.base(0),
        tote + Vector3::new(0.0, 0.1, 0.0),
        0.25,
        0.5,
        100,
        2,
    );
    let b = grasps_near(
        ev.robot(1),
        ev.base(1),
        tote - Vector3::new(0.0, 0.1, 0.0),
        0.25,
        0.5,
        100,
        3,
    );
    // Every other pair arrives in the swapped order, as an unordered prior would produce it.
    let pairs: Vec<[Isometry3<f64>; 2]> = a
        .iter()
        .zip(&b)
        .enumerate()
        .map(|(i, (x, y))| if i % 2 == 0 { [*x, *y] } else { [*y, *x] })
        .collect();
    let e = ev.evaluate(&pairs);
    println!(
        "dual: {} pairs, cloud {} points, both reachable {}, inter-free {}, swapped {}, feasible {}",
        pairs.len(),
        ev.cloud_len(),
        e.iter()
            .filter(|d| d.arms.iter().all(|g| g.verdicts.reachable))
            .count(),
        e.iter().filter(|d| d.collision_free_inter).count(),
        e.iter().filter(|d| d.swapped).count(),
        e.iter().filter(|d| d.feasible).count()
    );
    let mut why = std::collections::BTreeMap::new();
    for d in &e {
        for g in &d.arms {
            if let Some(m) = &g.measures {
                if !g.verdicts.collision_free_env {
                    *why.entry(format!(
                        "env:{}:{:?}",
                        m.env_obstacle.clone().unwrap_or_default(),
                        m.env_sphere
                    ))
                    .or_insert(0) += 1;
                }
                if !g.verdicts.collision_free_self {
                    *why.entry("self".to_string()).or_insert(0) += 1;
                }
                if !g.verdicts.collision_free_object {
                    *why.entry("object".to_string()).or_insert(0) += 1;
                }
            }
        }
    }
    println!("dual arm failures: {why:?}");
    c.bench_function("reward/dual_arm_evaluate_100", |bch| {
        bch.iter(|| black_box(ev.evaluate(black_box(&pairs))))
    });
    let residual = DualArmEvaluator::from_scene(
        &scene,
        DualPlacement::Scene,
        &EvaluatorOptions {
            ik_choice: IkChoice::Residual,
            ..options()
        },
    )
    .expect("evaluator");
    println!(
        "dual (IkChoice::Residual): feasible {}",
        residual
            .evaluate(&pairs)
            .iter()
            .filter(|d| d.feasible)
            .count()
    );
    c.bench_function("reward/dual_arm_evaluate_100_residual_choice", |bch| {
        bch.iter(|| black_box(residual.evaluate(black_box(&pairs))))
    });
    // The paper's rule verbatim: all four (arm, pose) IK solves for every pair.
    let ev = ev.with_exhaustive_assignment(true);
    c.bench_function("reward/dual_arm_evaluate_100_exhaustive", |bch| {
        bch.iter(|| black_box(ev.evaluate(black_box(&pairs))))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = single, dual
}
criterion_main!(benches);
