//! Unit tests of the parent module.

use super::*;
use grasp_core::robot::builtin;
use grasp_core::scene::Scene;
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};

/// The block's centre: a 4 × 4 × 10 cm box in front of a Panda at the origin.
pub(crate) const OBJ: [f64; 3] = [0.5, 0.0, 0.4];

fn scene_text(wall: &str) -> String {
    format!(
        r#"
name = "refine_test"
[[robots]]
name = "arm"
model = "panda"
base = {{ xyz = [0.0, 0.0, 0.0] }}

[[obstacles]]
name = "floor"
pose = {{ xyz = [0.0, 0.0, -0.001] }}
shape = {{ type = "plane" }}
{wall}
[object]
name = "block"
pose = {{ xyz = [0.5, 0.0, 0.4] }}
shape = {{ type = "box", size = [0.04, 0.04, 0.10] }}
"#
    )
}

fn evaluator(scene: &Scene) -> Arc<SingleArmEvaluator> {
    Arc::new(
        SingleArmEvaluator::new(
            builtin::panda(),
            scene,
            ArmPlacement::Only,
            &EvaluatorOptions::default(),
        )
        .unwrap(),
    )
}

/// A top-down grasp of the block, fingers closing along x, the open palm 2 mm above the block's
/// top face.
pub(crate) fn top_grasp() -> SE3 {
    let z = -Vector3::z();
    let x = Vector3::x();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let c = Vector3::from(OBJ);
    let palm = grasp_core::robot::Gripper::franka_hand().palm;
    let depth = palm.center.z + palm.half_extents.z + 0.05 + 0.002;
    SE3::from_isometry(&Isometry3::from_parts(
        Translation3::from(c - z * depth),
        UnitQuaternion::from_rotation_matrix(&r),
    ))
}

/// The top of the block (m): the fingers of [`top_grasp`] reach below it, the palm stays above.
const OBJ_TOP: f64 = OBJ[2] + 0.05;

/// A scene whose wall, on the +x side of the fingers, cuts `depth` metres into the outermost
/// finger sphere of [`top_grasp`] (measured in the wall-free scene) and stays clear of the palm
/// and of the block.
///
/// The palm spheres of the Franka hand are large (r ≈ 4 cm) and hang to z ≈ 0.423, below the
/// block's top: the wall's top is put 8 mm under the lowest palm sphere, so that only finger
/// spheres reach it.
pub(crate) fn grazing_scene(depth: f64) -> Scene {
    wall_scene(depth, false)
}

/// The wall of [`grazing_scene`] with its face 4 mm into the finger spheres but its top raised
/// to 5 mm above the block's top, so that the palm sinks ≈ 3 cm into it: a deep collision of
/// the hand. (Deep finger collisions are not used: a finger sphere pushed past its own
/// radius into the wall has its centre inside it, and `scene::sdf::min_clearance` skips a
/// sphere when `aabb_lower_bound − r ≥ best`, but that bound is 0, not a lower bound on the
/// signed distance, inside the box: once one finger sphere is in deeper than the next one's
/// radius, the deeper ones are never looked at, so `d_env` under-reports, e.g. −0.0168 m for
/// a 0.025 m finger depth.)
fn deep_scene() -> Scene {
    wall_scene(0.004, true)
}

fn wall_scene(depth: f64, over_the_palm: bool) -> Scene {
    let open = Scene::from_toml_str(&scene_text(""), "open", None).unwrap();
    let ev = evaluator(&open);
    let e = ev.evaluate_one(&top_grasp().to_isometry());
    assert!(
        e.verdicts.feasible,
        "the top grasp must be feasible without the wall: {e:?}"
    );
    let robot = ev.robot();
    let centres = robot
        .sphere_centres(ev.base(), &e.q, ev.gripper_opening())
        .unwrap();
    let radii = robot.sphere_radii();
    let gripper = robot.spheres().len()..centres.len();
    let palm_bottom = gripper
        .clone()
        .filter(|&i| centres[i].z > OBJ_TOP)
        .map(|i| centres[i].z - radii[i])
        .fold(f64::INFINITY, f64::min);
    assert!(
        palm_bottom.is_finite() && palm_bottom > OBJ[2],
        "palm spheres not found: {palm_bottom}"
    );
    let finger_top = palm_bottom - 0.008;
    // Finger spheres reaching below that top; the outermost one with its centre below it
    // penetrates the wall's face by exactly `depth`, the others by at most that.
    let fingers: Vec<usize> = gripper
        .filter(|&i| centres[i].z < OBJ_TOP && centres[i].z - radii[i] < finger_top)
        .collect();
    let x_max = fingers
        .iter()
        .map(|&i| centres[i].x + radii[i])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        x_max.is_finite() && x_max > OBJ[0] + 0.03,
        "finger spheres not found: {x_max}"
    );
    assert!(
        fingers
            .iter()
            .any(|&i| centres[i].z < finger_top && centres[i].x + radii[i] == x_max),
        "the outermost finger sphere must hang below the wall's top"
    );
    let top = if over_the_palm {
        OBJ_TOP + 0.005
    } else {
        finger_top
    };
    let (face, thick, bottom) = (x_max - depth, 0.06, 0.30);
    let wall = format!(
        "\n[[obstacles]]\nname = \"wall\"\npose = {{ xyz = [{}, 0.0, {}] }}\nshape = {{ type = \"box\", size = [{thick}, 0.3, {}] }}\n",
        face + 0.5 * thick,
        0.5 * (top + bottom),
        top - bottom
    );
    Scene::from_toml_str(&scene_text(&wall), "wall", None).unwrap()
}

fn frame() -> ObjectFrame {
    ObjectFrame {
        centroid: Vector3::from(OBJ),
        kappa: 8.0,
    }
}

fn state(pose: SE3) -> GraspGenState {
    GraspGenState {
        chart: frame().encode(&pose),
        pose,
    }
}

fn refinement(scene: &Scene, config: RefineConfig) -> LocalRefinement<SingleArm> {
    LocalRefinement::single(evaluator(scene), frame(), config).unwrap()
}

fn same(a: &GraspGenState, b: &GraspGenState) -> bool {
    a.chart == b.chart
        && a.pose.translation == b.pose.translation
        && a.pose.rotation.to_quaternion() == b.pose.rotation.to_quaternion()
}

#[test]
fn a_grazing_grasp_becomes_feasible() {
    let scene = grazing_scene(0.004);
    let lr = refinement(&scene, RefineConfig::default());
    let ev = &lr.kind.evaluator;
    let parent = ev.evaluate_one(&top_grasp().to_isometry());
    let v = parent.verdicts;
    assert!(
        !v.collision_free_env && v.reachable && v.collision_free_object && v.collision_free_self,
        "{parent:?}"
    );
    let viol = arm_violation(&parent, ev.ik_config());
    assert!(
        (viol - 0.004).abs() < 1e-9,
        "test premise: a 4 mm finger collision, got {viol}"
    );

    let mut states = vec![state(top_grasp())];
    let stats = lr.refine(&mut states, &mut StdRng::seed_from_u64(11));
    assert_eq!(
        (stats.attempted, stats.moved, stats.made_feasible),
        (1, 1, 1),
        "{stats:?}"
    );
    let after = ev.evaluate_one(&states[0].pose.to_isometry());
    assert!(after.verdicts.feasible, "{after:?}");
    // The chart is re-encoded from the new pose.
    let decoded = frame().decode(&states[0].chart);
    assert!((decoded.translation - states[0].pose.translation).norm() < 1e-12);
    // The move is local: centimetres, not a different grasp.
    assert!((states[0].pose.translation - top_grasp().translation).norm() < 0.05);
}

#[test]
fn a_deep_collision_is_not_near_feasible_and_stays() {
    let scene = deep_scene();
    let lr = refinement(&scene, RefineConfig::default());
    let ev = &lr.kind.evaluator;
    let parent = ev.evaluate_one(&top_grasp().to_isometry());
    let v = parent.verdicts;
    assert!(
        !v.collision_free_env && v.reachable && v.collision_free_object && v.collision_free_self,
        "{parent:?}"
    );
    let viol = arm_violation(&parent, ev.ik_config());
    let near = lr.config().near_feasible;
    assert!(
        viol.is_finite() && viol > 1.2 * near,
        "test premise: a collision well past {near} m, got {viol}"
    );

    let mut states = vec![state(top_grasp())];
    let before = states[0];
    let stats = lr.refine(&mut states, &mut StdRng::seed_from_u64(1));
    assert_eq!((stats.particles, stats.attempted), (1, 0), "{stats:?}");
    assert!(same(&states[0], &before));
    // The same particle is refined once the threshold admits it: the test checks the gate.
    let wide = refinement(
        &scene,
        RefineConfig {
            near_feasible: 2.0 * viol,
            ..RefineConfig::default()
        },
    );
    let stats = wide.refine(&mut states.clone(), &mut StdRng::seed_from_u64(1));
    assert_eq!(stats.attempted, 1, "{stats:?}");
}

/// Six feasible perturbations of [`top_grasp`] in the open scene: tilts of up to ~0.1 rad
/// bring a wrist sphere onto the block for some draws (`d_obj_min < 0`), and those are
/// skipped, so the premise "all feasible" holds by construction.
fn feasible_states(ev: &SingleArmEvaluator) -> Vec<GraspGenState> {
    let mut rng = StdRng::seed_from_u64(5);
    let states: Vec<GraspGenState> = (0..200)
        .map(|_| state(perturb_pose(&top_grasp(), 0.01, 0.1, &mut rng)))
        .filter(|s| ev.evaluate_one(&s.pose.to_isometry()).verdicts.feasible)
        .take(6)
        .collect();
    assert_eq!(states.len(), 6, "too few feasible perturbations");
    states
}

#[test]
fn feasible_particles_are_never_made_infeasible() {
    let scene = Scene::from_toml_str(&scene_text(""), "open", None).unwrap();
    let ev = evaluator(&scene);
    let states = feasible_states(&ev);
    let before: Vec<GraspEvaluation> = states
        .iter()
        .map(|s| ev.evaluate_one(&s.pose.to_isometry()))
        .collect();
    assert!(
        before.iter().all(|e| e.verdicts.feasible),
        "premise: all feasible"
    );

    // Default: feasible particles are not touched at all.
    let mut untouched = states.clone();
    let stats = refinement(&scene, RefineConfig::default())
        .refine(&mut untouched, &mut StdRng::seed_from_u64(2));
    assert_eq!(stats.attempted, 0);
    assert!(untouched.iter().zip(&states).all(|(a, b)| same(a, b)));

    // Allowed to move them: only to feasible grasps with a higher reward.
    let config = RefineConfig {
        refine_feasible: true,
        ..RefineConfig::default()
    };
    let mut moved = states.clone();
    let stats = refinement(&scene, config).refine(&mut moved, &mut StdRng::seed_from_u64(2));
    assert_eq!(stats.attempted, states.len());
    let mut changed = 0;
    for ((s, b), orig) in moved.iter().zip(&before).zip(&states) {
        let e = ev.evaluate_one(&s.pose.to_isometry());
        assert!(
            e.verdicts.feasible && e.reward >= b.reward,
            "{e:?} vs {b:?}"
        );
        if !same(s, orig) {
            changed += 1;
            assert!(
                e.reward > b.reward,
                "a feasible particle moved without a reward gain"
            );
        }
    }
    assert_eq!(changed, stats.moved, "{stats:?}");
}

#[test]
fn non_acting_levels_leave_states_untouched() {
    let scene = grazing_scene(0.004);
    let lr = refinement(&scene, RefineConfig::default());
    let original = vec![state(top_grasp()); 3];
    let ctx = |level| MoveContext {
        level,
        noise_scale: 0.1,
        is_last: false,
    };
    for level in [9, 5, 2] {
        let mut s = original.clone();
        lr.rejuvenate(
            &ctx(level),
            &mut s,
            &[false, true, true],
            &mut StdRng::seed_from_u64(0),
        );
        assert!(
            s.iter().zip(&original).all(|(a, b)| same(a, b)),
            "level {level}"
        );
    }
    // At an acting level every near-feasible particle moves, duplicates or not.
    let mut s = original.clone();
    lr.rejuvenate(
        &ctx(1),
        &mut s,
        &[false, true, true],
        &mut StdRng::seed_from_u64(0),
    );
    assert!(s.iter().zip(&original).all(|(a, b)| !same(a, b)));
}

#[test]
fn same_seed_same_result() {
    let scene = grazing_scene(0.004);
    let lr = refinement(&scene, RefineConfig::default());
    let mut rng = StdRng::seed_from_u64(4);
    let original: Vec<GraspGenState> = (0..5)
        .map(|_| state(perturb_pose(&top_grasp(), 0.003, 0.02, &mut rng)))
        .collect();
    let run = |seed| {
        let mut s = original.clone();
        let stats = lr.refine(&mut s, &mut StdRng::seed_from_u64(seed));
        (s, stats)
    };
    let (a, sa) = run(9);
    let (b, sb) = run(9);
    assert_eq!(sa, sb);
    assert!(a.iter().zip(&b).all(|(x, y)| same(x, y)));
    assert!(sa.moved > 0, "{sa:?}");
}

#[test]
fn bad_configs_name_the_field() {
    let check = |c: RefineConfig, field: &str| {
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    };
    check(
        RefineConfig {
            neighbours: 0,
            ..Default::default()
        },
        "neighbours",
    );
    check(
        RefineConfig {
            sigma_rot: f64::NAN,
            ..Default::default()
        },
        "sigma_rot",
    );
    check(
        RefineConfig {
            damping: 0.0,
            ..Default::default()
        },
        "damping",
    );
    check(
        RefineConfig {
            near_feasible: -1.0,
            ..Default::default()
        },
        "near_feasible",
    );
    let toml_cfg: RefineConfig = toml::from_str("neighbours = 4").unwrap();
    assert_eq!(toml_cfg.neighbours, 4);
    assert_eq!(toml_cfg.levels, vec![1, 0]);
}

#[test]
fn jacobian_step_moves_towards_the_target() {
    let robot = builtin::panda();
    let base = Isometry3::identity();
    let q = robot.home().to_vec();
    let here = robot.fk_tool(&base, &q).unwrap();
    let target = SE3::from_isometry(&here)
        .compose(&SE3::exp(&Vector6::new(0.01, -0.005, 0.0, 0.0, 0.02, 0.0)))
        .to_isometry();
    let q2 = damped_jacobian_step(&robot, &base, &q, &target, 0.05).unwrap();
    let there = robot.fk_tool(&base, &q2).unwrap();
    let before = residual_norm(&target, &here);
    let after = residual_norm(&target, &there);
    assert!(after < 0.2 * before, "{before} -> {after}");
}

fn residual_norm(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm() + 0.1 * a.rotation.angle_to(&b.rotation)
}
