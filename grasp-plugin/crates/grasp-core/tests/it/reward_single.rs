//! Single-arm reward: collision verdicts in a walled scene, reachability, bounds, residual
//! consistency, determinism and non-finite input.

use grasp_core::reward::{
    ArmPlacement, CloudSource, EvaluatorOptions, GraspEvaluation, RewardError, SingleArmEvaluator,
};
use grasp_core::robot::{IkConfig, builtin, so3_log};
use grasp_core::scene::PointCloud;
use grasp_core::scene::Scene;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use smc_core::Potential;

/// Object: a 4 × 4 × 10 cm box floating at (0.5, 0, 0.4) in front of a Panda at the origin.
/// A wall (x 0.2..0.8, z 0..0.8) stands on the object's +Y side with its face at y = 0.13:
/// any grasp approaching from +Y puts the hand and forearm through it, grasps from -Y or from
/// above leave it alone.
const WALL_SCENE: &str = r#"
name = "wall_test"
[[robots]]
name = "arm"
model = "panda"
base = { xyz = [0.0, 0.0, 0.0] }

[[obstacles]]
name = "floor"
pose = { xyz = [0.0, 0.0, -0.001] }
shape = { type = "plane" }

[[obstacles]]
name = "wall"
pose = { xyz = [0.5, 0.14, 0.4] }
shape = { type = "box", size = [0.6, 0.02, 0.8] }

[object]
name = "block"
pose = { xyz = [0.5, 0.0, 0.4] }
shape = { type = "box", size = [0.04, 0.04, 0.10] }
"#;

const OBJ: [f64; 3] = [0.5, 0.0, 0.4];

fn wall_scene() -> Scene {
    Scene::from_toml_str(WALL_SCENE, "wall_test", None).unwrap()
}

fn evaluator(seed: u64) -> SingleArmEvaluator {
    let opts = EvaluatorOptions {
        seed,
        ..Default::default()
    };
    SingleArmEvaluator::new(builtin::panda(), &wall_scene(), ArmPlacement::Only, &opts).unwrap()
}

/// A grasp with approach axis `z` and closing axis `x`, whose fingertip-side depth `depth`
/// (from the gripper base) lands at the object's centre.
fn grasp(z: Vector3<f64>, x: Vector3<f64>, depth: f64) -> Isometry3<f64> {
    let z = z.normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let c = Vector3::from(OBJ);
    Isometry3::from_parts(
        Translation3::from(c - z * depth),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// From above, along the block's 10 cm: the open palm must stay 2 mm above its top face, so the
/// pads hold only the block's upper part.
fn top() -> Isometry3<f64> {
    let palm = grasp_core::robot::Gripper::franka_hand().palm;
    grasp(
        -Vector3::z(),
        Vector3::x(),
        palm.center.z + palm.half_extents.z + 0.05 + 0.002,
    )
}
/// From the side, closing across the 4 cm width: the pads hold the block's middle.
fn from_minus_y() -> Isometry3<f64> {
    grasp(Vector3::y(), Vector3::x(), 0.09)
}
fn from_plus_y() -> Isometry3<f64> {
    grasp(-Vector3::y(), Vector3::x(), 0.09)
}

/// The wall scene without its wall: the control that shows the wall causes the verdicts.
fn open_scene() -> Scene {
    let text = WALL_SCENE.replace(
        "name = \"wall\"\npose = { xyz = [0.5, 0.14, 0.4] }",
        "name = \"wall\"\npose = { xyz = [0.5, 2.14, 0.4] }",
    );
    assert_ne!(text, WALL_SCENE);
    Scene::from_toml_str(&text, "open_test", None).unwrap()
}

fn eval_in(scene: &Scene, seed: u64) -> SingleArmEvaluator {
    let opts = EvaluatorOptions {
        seed,
        ..Default::default()
    };
    SingleArmEvaluator::new(builtin::panda(), scene, ArmPlacement::Only, &opts).unwrap()
}

fn m(e: &GraspEvaluation) -> &grasp_core::reward::GraspMeasures {
    e.measures.as_ref().expect("finite evaluation has measures")
}

#[test]
fn wall_blocks_the_plus_y_approach_only() {
    let ev = evaluator(0);
    let [t, my, py] = [top(), from_minus_y(), from_plus_y()];
    let e = ev.evaluate(&[t, my, py]);
    for (name, g) in [("top", &e[0]), ("-y", &e[1])] {
        assert!(g.verdicts.reachable, "{name}: {g:?}");
        assert!(g.verdicts.collision_free_env, "{name}: {:?}", g.measures);
        assert!(g.verdicts.feasible, "{name}: {:?}", g.verdicts);
        assert!(g.terms.env > 0.0);
    }
    let b = &e[2];
    assert!(b.verdicts.reachable, "{b:?}");
    assert!(
        !b.verdicts.collision_free_env && !b.verdicts.feasible,
        "{b:?}"
    );
    assert_eq!(m(b).env_obstacle.as_deref(), Some("wall"));
    assert!(m(b).d_env.unwrap() < 0.0 && b.terms.env < 0.0);
    assert!(
        b.reward < e[1].reward,
        "blocked {} vs free {}",
        b.reward,
        e[1].reward
    );

    // Control: the same grasp without the wall is collision-free.
    let open = eval_in(&open_scene(), 0).evaluate_one(&py);
    assert!(open.verdicts.feasible, "{open:?}");
    assert!(open.reward > b.reward);
}

#[test]
fn object_verdict_counts_arm_spheres_not_gripper_spheres() {
    // Fingers at the block's 4 cm width: their spheres (a cover of the finger boxes, larger than
    // them) overlap the object, which is what a grasp does, and must not count in `d_obj`.
    let opts = EvaluatorOptions {
        gripper_opening: Some(0.04),
        ..Default::default()
    };
    let ev = SingleArmEvaluator::new(builtin::panda(), &wall_scene(), ArmPlacement::Only, &opts)
        .unwrap();
    let g = ev.evaluate_one(&from_minus_y());
    let cloud = grasp_core::reward::resolve_cloud(ev.scene(), &opts).unwrap();
    let robot = ev.robot();
    let centres = robot
        .sphere_centres(ev.base(), &g.q, ev.gripper_opening())
        .unwrap();
    let radii = robot.sphere_radii();
    let clear = |range: std::ops::Range<usize>| {
        range
            .flat_map(|i| cloud.points().iter().map(move |p| (p, i)))
            .map(|(p, i)| (centres[i] - p).norm() - radii[i])
            .fold(f64::INFINITY, f64::min)
    };
    let n_arm = robot.spheres().len();
    assert!(
        clear(n_arm..robot.num_spheres()) < 0.0,
        "fingers should touch the object"
    );
    assert!((clear(0..n_arm) - m(&g).d_obj_min).abs() < 1e-9);
    assert!(g.verdicts.collision_free_object && m(&g).d_obj > 0.0);

    // Pushing the hand 9 cm deeper drives the flange and wrist spheres into the block.
    let deep = ev.evaluate_one(&grasp(Vector3::y(), Vector3::x(), 0.0));
    assert!(deep.verdicts.reachable, "{deep:?}");
    assert!(
        !deep.verdicts.collision_free_object && !deep.verdicts.feasible,
        "{:?}",
        deep.measures
    );
    assert!(m(&deep).d_obj_min < 0.0 && deep.terms.obj < g.terms.obj);
}

#[test]
fn a_free_grasp_near_home_is_feasible_and_a_far_one_unreachable() {
    let ev = eval_in(&open_scene(), 1);
    let robot = ev.robot();
    let home = robot.fk_tool(ev.base(), robot.home()).unwrap();
    let near = Isometry3::translation(0.02, -0.01, -0.03) * home;
    let far = Isometry3::translation(3.0, 0.0, 0.5) * home;
    let e = ev.evaluate(&[home, near, far]);
    for g in &e[..2] {
        assert!(g.verdicts.feasible, "{g:?}");
        assert!(m(g).e_pos < 1e-3 && g.terms.ik > -0.05);
    }
    let f = &e[2];
    assert!(!f.verdicts.reachable && !f.verdicts.feasible);
    assert!(f.terms.ik < -0.999, "r_IK {}", f.terms.ik);
    assert!(m(f).e_pos > 1.5);
}

fn random_poses(n: usize, seed: u64) -> Vec<Isometry3<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let t = Vector3::new(
                rng.random_range(-0.2..1.2),
                rng.random_range(-0.8..0.8),
                rng.random_range(-0.1..1.2),
            );
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let rot = UnitQuaternion::from_scaled_axis(axis * 2.0);
            Isometry3::from_parts(Translation3::from(t), rot)
        })
        .collect()
}

#[test]
fn terms_and_totals_are_bounded_and_sum_to_eq_14() {
    let ev = evaluator(2);
    let c = *ev.config();
    let mut poses = random_poses(40, 5);
    poses.extend([top(), from_minus_y(), from_plus_y()]);
    let e = ev.evaluate(&poses);
    let mut reachable = 0;
    for g in &e {
        let t = &g.terms;
        for v in [t.ik, t.env, t.obj, t.self_, t.grip] {
            assert!((-1.0..=1.0).contains(&v), "{t:?}");
        }
        assert!(t.ik <= 0.0 && t.grip <= 0.0);
        let sum = c.weights.ik * t.ik
            + c.weights.env * t.env
            + c.weights.obj * t.obj
            + c.weights.self_ * t.self_
            + c.weights.grip * t.grip;
        assert!((sum - g.reward).abs() < 1e-12 && g.reward == t.total);
        assert!(g.reward.abs() <= ev.bound());
        let mm = m(g);
        assert!((t.ik - (-mm.e_ik / c.scales.ik).tanh()).abs() < 1e-12);
        assert!((t.obj - (mm.d_obj / c.scales.obj).tanh()).abs() < 1e-12);
        let d_grip = mm.d_grip.expect("the Panda has a gripper");
        assert!((t.grip - (d_grip.min(0.0) / c.scales.grip).tanh()).abs() < 1e-12);
        assert!(mm.d_obj_min <= mm.d_obj + 1e-12);
        assert_eq!(
            g.verdicts.feasible,
            g.verdicts.reachable
                && g.verdicts.collision_free_env
                && g.verdicts.collision_free_self
                && g.verdicts.collision_free_object
        );
        reachable += g.verdicts.reachable as usize;
    }
    // The random batch mixes reachable and unreachable poses.
    assert!(reachable > 3 && reachable < e.len(), "{reachable}");
}

#[test]
fn reported_residuals_match_fk_of_the_returned_configuration() {
    let ev = evaluator(3);
    let robot = ev.robot();
    let ik = ev.ik_config().clone();
    let mut poses = random_poses(20, 9);
    poses.push(top());
    for (pose, g) in poses.iter().zip(ev.evaluate(&poses)) {
        assert!(robot.chain().within_limits(&g.q));
        let fk = robot.fk_tool(ev.base(), &g.q).unwrap();
        let e_pos = (pose.translation.vector - fk.translation.vector).norm();
        let r = pose.rotation.to_rotation_matrix().into_inner()
            * fk.rotation.to_rotation_matrix().into_inner().transpose();
        let e_rot = so3_log(&r).norm();
        let mm = m(&g);
        assert!((mm.e_pos - e_pos).abs() < 1e-9, "{} vs {e_pos}", mm.e_pos);
        assert!((mm.e_rot - e_rot).abs() < 1e-9, "{} vs {e_rot}", mm.e_rot);
        assert!((mm.e_ik - (ik.w_pos * e_pos + ik.w_rot * e_rot)).abs() < 1e-9);
        assert_eq!(
            g.verdicts.reachable,
            e_pos <= ik.reach_pos && e_rot <= ik.reach_rot
        );
        // IK's own report for the same target is never better than what the evaluator found
        // by a large margin (both are multi-start searches with the same budget).
        let direct = robot.ik(ev.base(), pose, &IkConfig::default()).unwrap();
        if direct.reachable {
            assert!(
                mm.e_ik < 0.05,
                "direct IK reaches it, evaluator e_IK {}",
                mm.e_ik
            );
        }
    }
}

#[test]
fn same_seed_same_output_independent_of_order_and_threads() {
    let poses = random_poses(24, 11);
    let a = evaluator(7).evaluate(&poses);
    let b = evaluator(7).evaluate(&poses);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let rev: Vec<_> = poses.iter().rev().copied().collect();
    let mut r = evaluator(7).evaluate(&rev);
    r.reverse();
    assert_eq!(a, r);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let one = pool.install(|| evaluator(7).evaluate(&poses));
    assert_eq!(a, one);
    // Round trip through JSON keeps the breakdown (serde_json's default float parser may be off
    // by one ulp, hence the tolerance).
    let back: Vec<GraspEvaluation> =
        serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
    for (x, y) in back.iter().zip(&a) {
        assert!(
            (x.reward - y.reward).abs() < 1e-12
                && x.verdicts == y.verdicts
                && x.q.len() == y.q.len()
        );
        assert_eq!(
            x.measures.as_ref().map(|m| m.env_obstacle.clone()),
            y.measures.as_ref().map(|m| m.env_obstacle.clone())
        );
    }
}

#[test]
fn non_finite_poses_get_the_lowest_reward_without_nan() {
    let ev = evaluator(0);
    let mut nan = top();
    nan.translation.vector.x = f64::NAN;
    let mut inf = top();
    inf.rotation =
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::INFINITY, 0.0, 0.0, 0.0));
    let e = ev.evaluate(&[nan, top(), inf]);
    for g in [&e[0], &e[2]] {
        assert!(g.non_finite && g.measures.is_none() && g.q.is_empty());
        assert_eq!(g.reward, -ev.bound());
        assert_eq!(g.verdicts, grasp_core::reward::Verdicts::default());
        assert!(serde_json::to_string(g).is_ok());
    }
    assert!(!e[1].non_finite && e[1].verdicts.feasible);
    let mut out = [0.0; 3];
    ev.reward(&[nan, top(), inf], &mut out);
    assert!(out.iter().all(|r| r.is_finite()));
    assert_eq!(out, [e[0].reward, e[1].reward, e[2].reward]);
}

#[test]
fn potential_matches_the_evaluation_totals() {
    let ev = evaluator(4);
    let poses = random_poses(16, 2);
    let mut out = vec![0.0; poses.len()];
    Potential::<Isometry3<f64>>::reward(&ev, &poses, &mut out);
    let totals: Vec<f64> = ev.evaluate(&poses).iter().map(|g| g.reward).collect();
    assert_eq!(out, totals);
    // The same through the manifolds crate's SE(3) state.
    let se3: Vec<manifolds::SE3> = poses.iter().map(manifolds::SE3::from_isometry).collect();
    let mut out2 = vec![0.0; poses.len()];
    Potential::<manifolds::SE3>::reward(&ev, &se3, &mut out2);
    for (a, b) in out.iter().zip(&out2) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn warm_start_and_fixed_configuration_reuse_the_same_computation() {
    let ev = evaluator(0);
    let g = ev.evaluate_one(&top());
    let at = ev.evaluate_at(&top(), &g.q).unwrap();
    assert_eq!(at.reward, g.reward);
    assert_eq!(at.verdicts, g.verdicts);
    let warm = ev.evaluate_from(&top(), &g.q).unwrap();
    assert!(warm.verdicts.feasible && (warm.reward - g.reward).abs() < 1e-3);
    assert!(matches!(
        ev.evaluate_at(&top(), &[0.0; 3]),
        Err(RewardError::WarmStart(_))
    ));
}

#[test]
fn construction_errors_name_the_problem() {
    let scene = wall_scene();
    let mut opts = EvaluatorOptions::default();
    opts.reward.scales.env = -1.0;
    let e =
        SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts).unwrap_err();
    assert!(e.to_string().contains("scales.env"), "{e}");

    let two = grasp_core::scene::builtin::load("dual_arm_box").unwrap();
    let e = SingleArmEvaluator::from_scene(&two, ArmPlacement::Only, &EvaluatorOptions::default())
        .unwrap_err();
    assert!(
        matches!(
            e,
            RewardError::PlacementCount {
                found: 2,
                expected: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        SingleArmEvaluator::from_scene(&two, ArmPlacement::Index(1), &EvaluatorOptions::default())
            .is_ok()
    );
    let e =
        SingleArmEvaluator::from_scene(&two, ArmPlacement::Index(2), &EvaluatorOptions::default())
            .unwrap_err();
    assert!(
        matches!(e, RewardError::PlacementIndex { index: 2, found: 2 }),
        "{e}"
    );

    let opts = EvaluatorOptions {
        cloud: CloudSource::Scene,
        ..Default::default()
    };
    let e =
        SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts).unwrap_err();
    assert_eq!(e, RewardError::MissingCloud);
    let opts = EvaluatorOptions {
        cloud: CloudSource::Sampled { points: 0 },
        ..Default::default()
    };
    let e =
        SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts).unwrap_err();
    assert_eq!(e, RewardError::EmptyCloud);
    let opts = EvaluatorOptions {
        gripper_opening: Some(0.5),
        ..Default::default()
    };
    assert!(matches!(
        SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts),
        Err(RewardError::Opening(_))
    ));
    let ik = IkConfig {
        num_starts: 0,
        ..Default::default()
    };
    let opts = EvaluatorOptions {
        ik,
        ..Default::default()
    };
    assert!(matches!(
        SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts),
        Err(RewardError::Ik(_))
    ));
    let mut bad = Isometry3::identity();
    bad.translation.vector.z = f64::NAN;
    let e = SingleArmEvaluator::new(
        builtin::panda(),
        &scene,
        ArmPlacement::Base(bad),
        &EvaluatorOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, RewardError::NonFiniteBase { .. }));
}

#[test]
fn a_given_cloud_is_used() {
    let scene = wall_scene();
    // One point right at the flange of the top grasp: the object term must turn negative.
    let ev = evaluator(0);
    let g = ev.evaluate_one(&top());
    let flange = ev.robot().fk_flange(ev.base(), &g.q).unwrap();
    let cloud = PointCloud::new(vec![Point3::from(flange.translation.vector)], None).unwrap();
    let opts = EvaluatorOptions {
        cloud: CloudSource::Given(cloud),
        ..Default::default()
    };
    let ev2 = SingleArmEvaluator::new(builtin::panda(), &scene, ArmPlacement::Only, &opts).unwrap();
    assert_eq!(ev2.cloud_len(), 1);
    let g2 = ev2.evaluate_at(&top(), &g.q).unwrap();
    assert!(m(&g2).d_obj_min < 0.0 && !g2.verdicts.collision_free_object);
}

#[test]
fn self_clearance_is_the_minimum_over_checked_pairs() {
    let ev = evaluator(0);
    let robot = ev.robot();
    let model = ev.self_collision();
    let radii = robot.sphere_radii();
    let mut rng = StdRng::seed_from_u64(21);
    let (mut colliding, n) = (0, 400);
    for _ in 0..n {
        let q: Vec<f64> = robot
            .chain()
            .variables()
            .iter()
            .map(|v| {
                let (lo, hi) = v.sampling_range();
                rng.random_range(lo..hi)
            })
            .collect();
        let g = ev.evaluate_at(&top(), &q).unwrap();
        let c = robot
            .sphere_centres(ev.base(), &q, ev.gripper_opening())
            .unwrap();
        let brute = model
            .pairs()
            .iter()
            .map(|&(i, j)| {
                (c[i as usize] - c[j as usize]).norm() - radii[i as usize] - radii[j as usize]
            })
            .fold(f64::INFINITY, f64::min);
        let d = m(&g).d_self.unwrap();
        assert!((d - brute).abs() < 1e-12, "{d} vs {brute}");
        let (i, j) = m(&g).self_pair.unwrap();
        assert!(model.is_checked(i, j) && model.bodies()[i].abs_diff(model.bodies()[j]) >= 2);
        assert_eq!(g.verdicts.collision_free_self, d > 0.0);
        colliding += (d <= 0.0) as usize;
    }
    // Real self-collisions exist among random configurations, but they are the exception once
    // the modelling overlaps are ignored (about 4 % for the Panda).
    assert!(colliding > 0 && colliding < n / 8, "{colliding} of {n}");
}
