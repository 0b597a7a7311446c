//! Dual-arm reward (Eq. 15): assignment by IK residual, swap invariance, inter-arm clearance,
//! bounds, determinism, non-finite input and construction errors, on the built-in dual-arm scene.

use grasp_core::reward::{
    DualArmEvaluator, DualEvaluation, DualPlacement, EvaluatorOptions, RewardError,
};
use grasp_core::robot::{IkConfig, dual_assign};
use grasp_core::scene::{Scene, builtin};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use smc_core::Potential;

/// Two UR5e across a table with a tote: the scene these tests were written against (the
/// built-in `dual_arm_box` is now the curated Box scene).
fn scene() -> Scene {
    let text = include_str!("scenes/legacy_dual_arm_box.toml");
    Scene::from_toml_str(text, "legacy_dual_arm_box.toml", None).unwrap()
}

fn evaluator(seed: u64) -> DualArmEvaluator {
    let opts = EvaluatorOptions {
        seed,
        ..Default::default()
    };
    DualArmEvaluator::from_scene(&scene(), DualPlacement::Scene, &opts).unwrap()
}

/// Gripper pose with approach `z`, closing axis `x`, base at `at`.
fn pose(at: Point3<f64>, z: Vector3<f64>, x: Vector3<f64>) -> Isometry3<f64> {
    let z = z.normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
    Isometry3::from_parts(
        Translation3::from(at.coords),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Top-down grasps on the tote (yaw 0.2) at local y = ±0.08, closing along the tote's long axis;
/// the fingertips end 3 cm below the top face (z = 0.55).
fn tote_pair() -> [Isometry3<f64>; 2] {
    let tote = Isometry3::from_parts(
        Translation3::new(0.6, 0.0, 0.475),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2),
    );
    let long = tote.rotation * Vector3::x();
    let at = |y: f64| tote * Point3::new(0.0, y, 0.0) + Vector3::new(0.0, 0.0, 0.075 - 0.03 + 0.15);
    [
        pose(at(0.08), -Vector3::z(), long),
        pose(at(-0.08), -Vector3::z(), long),
    ]
}

fn random_pairs(n: usize, seed: u64) -> Vec<[Isometry3<f64>; 2]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut one = || {
        let t = Vector3::new(
            rng.random_range(0.2..1.0),
            rng.random_range(-0.6..0.6),
            rng.random_range(0.45..1.0),
        );
        let a = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_scaled_axis(a * 2.0),
        )
    };
    (0..n).map(|_| [one(), one()]).collect()
}

fn check_eq_15(e: &DualEvaluation, ev: &DualArmEvaluator) {
    let c = ev.config();
    let expected = c.weights.inter * e.r_inter + e.arms[0].reward.min(e.arms[1].reward);
    assert!(
        (e.reward - expected).abs() < 1e-12,
        "{} vs {expected}",
        e.reward
    );
    assert!(e.reward.abs() <= ev.bound());
    assert!((-1.0..=1.0).contains(&e.r_inter));
    if let Some(d) = e.d_inter {
        assert!((e.r_inter - (d / c.scales.inter).tanh()).abs() < 1e-12);
        assert_eq!(e.collision_free_inter, d > 0.0);
    }
    assert_eq!(
        e.feasible,
        e.collision_free_inter && e.arms[0].verdicts.feasible && e.arms[1].verdicts.feasible
    );
    if let Some(other) = e.other_ik_total {
        assert!(e.ik_total <= other);
    }
}

#[test]
fn tote_pair_is_evaluated_with_breakdowns_and_is_swap_invariant() {
    let ev = evaluator(0);
    let [a, b] = tote_pair();
    let e = ev.evaluate(&[[a, b], [b, a]]);
    println!("{}", serde_json::to_string_pretty(&e[0]).unwrap());
    for x in &e {
        check_eq_15(x, &ev);
        assert!(!x.non_finite && x.arms.iter().all(|g| g.measures.is_some()));
        assert!(
            x.arms.iter().all(|g| g.verdicts.reachable),
            "{:?}",
            x.arms.iter().map(|g| g.verdicts).collect::<Vec<_>>()
        );
        assert!(x.d_inter.unwrap() > 0.0);
    }
    // Arm 0 ("left", at y = +0.65) takes the +y grasp whichever order the pair comes in.
    assert_eq!(e[0].pose_of_arm, [0, 1]);
    assert_eq!(e[1].pose_of_arm, [1, 0]);
    assert!(e[1].swapped && !e[0].swapped);
    assert_eq!(e[0].reward, e[1].reward);
    assert_eq!(e[0].arms, e[1].arms);
    assert_eq!(e[0].d_inter, e[1].d_inter);
}

#[test]
fn assignment_picks_the_lower_total_residual() {
    let ev = evaluator(1).with_exhaustive_assignment(true);
    // Each pose is within reach of the near arm only (UR5e reach ≈ 0.85 m).
    let near_left = pose(Point3::new(0.55, 0.3, 0.75), -Vector3::z(), Vector3::x());
    let near_right = pose(Point3::new(0.55, -0.3, 0.75), -Vector3::z(), Vector3::x());
    let e = ev.evaluate_one(&[near_right, near_left]);
    check_eq_15(&e, &ev);
    assert!(e.swapped && e.pose_of_arm == [1, 0], "{e:?}");
    let other = e.other_ik_total.unwrap();
    assert!(e.ik_total + 0.1 < other, "{} vs {other}", e.ik_total);
    // The default (early-out) evaluator makes the same choice without solving the far arm.
    let fast = evaluator(1).evaluate_one(&[near_right, near_left]);
    assert_eq!(fast.pose_of_arm, [1, 0]);
    assert_eq!(fast.other_ik_total, None);
    assert_eq!(fast.reward, e.reward);
    let sum = e.arms[0].measures.as_ref().unwrap().e_ik + e.arms[1].measures.as_ref().unwrap().e_ik;
    assert!((sum - e.ik_total).abs() < 1e-9);
    // The robot module's assignment agrees.
    let robots = [(ev.robot(0), ev.base(0)), (ev.robot(1), ev.base(1))];
    let r = dual_assign(robots, [&near_right, &near_left], &IkConfig::default()).unwrap();
    assert_eq!(r.swapped, e.swapped);

    // Over random pairs the chosen assignment is never the worse one, and swapping the pair
    // never changes the reward or which pose each arm gets, with or without the early-out.
    let pairs = random_pairs(12, 3);
    let swapped: Vec<_> = pairs.iter().map(|[a, b]| [*b, *a]).collect();
    for ev in [evaluator(1), ev] {
        let (xs, ys) = (ev.evaluate(&pairs), ev.evaluate(&swapped));
        for (i, (x, y)) in xs.iter().zip(&ys).enumerate() {
            check_eq_15(x, &ev);
            assert_eq!(x.reward, y.reward);
            assert_eq!(x.pose_of_arm, [y.pose_of_arm[1], y.pose_of_arm[0]]);
            let chosen = |e: &DualEvaluation, k: usize| pairs[i][e.pose_of_arm[k]];
            assert_eq!(chosen(x, 0), swapped[i][y.pose_of_arm[0]]);
        }
    }
}

#[test]
fn arms_reaching_into_the_same_spot_collide_with_each_other() {
    let ev = evaluator(0);
    let [a, _] = tote_pair();
    let e = ev.evaluate_one(&[a, a]);
    check_eq_15(&e, &ev);
    assert!(e.d_inter.unwrap() < 0.0 && !e.collision_free_inter && !e.feasible);
    assert!(e.r_inter < 0.0);
    let ok = ev.evaluate_one(&tote_pair());
    assert!(ok.collision_free_inter && ok.reward > e.reward);
}

#[test]
fn deterministic_bounded_and_nan_safe() {
    let pairs = random_pairs(16, 8);
    let a = evaluator(5).evaluate(&pairs);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| evaluator(5).evaluate(&pairs));
    assert_eq!(a, b);
    let ev = evaluator(5);
    for e in &a {
        check_eq_15(e, &ev);
    }
    let mut bad = tote_pair();
    bad[1].translation.vector.y = f64::INFINITY;
    let w = ev.evaluate_one(&bad);
    assert!(w.non_finite && !w.feasible && !w.collision_free_inter);
    assert_eq!(w.reward, -ev.bound());
    assert!(serde_json::to_string(&w).is_ok());
    let mut out = vec![0.0; 3];
    Potential::<[Isometry3<f64>; 2]>::reward(&ev, &[tote_pair(), bad, pairs[0]], &mut out);
    assert!(out.iter().all(|r| r.is_finite()));
    assert_eq!(out[1], -ev.bound());
    assert_eq!(out[2], a[0].reward);
    let se3 = [tote_pair(), bad, pairs[0]].map(|[x, y]| {
        [
            manifolds::SE3::from_isometry(&x),
            manifolds::SE3::from_isometry(&y),
        ]
    });
    let mut out2 = vec![0.0; 3];
    Potential::<[manifolds::SE3; 2]>::reward(&ev, &se3, &mut out2);
    assert_eq!(out2[1], -ev.bound());
    assert!((out2[0] - out[0]).abs() < 1e-6 && (out2[2] - out[2]).abs() < 1e-6);
}

#[test]
fn construction_errors() {
    let single = builtin::load("single_arm_shelf").unwrap();
    let e =
        DualArmEvaluator::from_scene(&single, DualPlacement::Scene, &EvaluatorOptions::default())
            .unwrap_err();
    assert!(
        matches!(
            e,
            RewardError::PlacementCount {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = DualArmEvaluator::from_scene(
        &scene(),
        DualPlacement::Indices([1, 1]),
        &EvaluatorOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e, RewardError::SamePlacement(1));
    let e = DualArmEvaluator::from_scene(
        &scene(),
        DualPlacement::Indices([0, 2]),
        &EvaluatorOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        RewardError::PlacementIndex { index: 2, found: 2 }
    ));
    let mut opts = EvaluatorOptions::default();
    opts.reward.weights.inter = -0.5;
    let e = DualArmEvaluator::from_scene(&scene(), DualPlacement::Scene, &opts).unwrap_err();
    assert!(e.to_string().contains("weights.inter"), "{e}");
}
