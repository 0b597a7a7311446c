//! Collision-aware IK choice: among the reachable IK starts the evaluator scores the one with
//! the most clearance, not the first that converged.

use grasp_core::reward::{
    ArmPlacement, EvaluatorOptions, GraspEvaluation, IkChoice, SingleArmEvaluator,
};
use grasp_core::robot::builtin;
use grasp_core::scene::Scene;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A Panda, a floor far below and a 3 cm ball to grasp, plus optional extra obstacle tables.
fn scene(extra: &str) -> Scene {
    let text = format!(
        r#"
[[robots]]
name = "arm"
model = "panda"

[[obstacles]]
name = "floor"
pose = {{ xyz = [0.0, 0.0, -0.2] }}
shape = {{ type = "plane" }}
{extra}
[object]
pose = {{ xyz = [0.5, 0.1, 0.3] }}
shape = {{ type = "sphere", radius = 0.03 }}
"#
    );
    Scene::from_toml_str(&text, "ik_choice.toml", None).unwrap()
}

/// Top-down grasp on the ball, closing along X, the open palm 5 mm above the ball.
fn top_grasp() -> Isometry3<f64> {
    let (x, z) = (Vector3::x(), -Vector3::z());
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
    let palm = grasp_core::robot::Gripper::franka_hand().palm;
    let depth = palm.center.z + palm.half_extents.z + 0.03 + 0.005;
    Isometry3::from_parts(
        Translation3::new(0.5, 0.1, 0.3 + depth),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

fn evaluate(scene: &Scene, choice: IkChoice) -> GraspEvaluation {
    let opts = EvaluatorOptions {
        ik_choice: choice,
        ..Default::default()
    };
    let ev = SingleArmEvaluator::new(builtin::panda(), scene, ArmPlacement::Only, &opts).unwrap();
    ev.evaluate_one(&top_grasp())
}

#[test]
fn a_clear_converged_start_beats_a_colliding_residual_best_one() {
    let free = scene("");
    let plain = evaluate(&free, IkChoice::Residual);
    assert!(plain.verdicts.feasible, "{plain:?}");
    // Without obstacles in the way the first converged start is already clear, so the default
    // choice keeps it: same configuration, same reward.
    assert_eq!(evaluate(&free, IkChoice::default()), plain);

    // Put a ball obstacle on the elbow of that configuration: the sphere farthest from both the
    // base and the grasp, so that the gripper and the object stay clear of it.
    let robot = builtin::panda();
    let centres = robot
        .sphere_centres(&Isometry3::identity(), &plain.q, 0.08)
        .unwrap();
    let target = Point3::from(top_grasp().translation.vector);
    let elbow = centres
        .iter()
        .max_by(|a, b| {
            let score = |p: &Point3<f64>| p.coords.norm().min((p - target).norm());
            score(a).total_cmp(&score(b))
        })
        .unwrap();
    assert!(
        (elbow - target).norm() > 0.25,
        "elbow {elbow:?} too close to the grasp"
    );
    let blocked = scene(&format!(
        "[[obstacles]]\nname = \"post\"\npose = {{ xyz = [{}, {}, {}] }}\nshape = {{ type = \"sphere\", radius = 0.05 }}\n",
        elbow.x, elbow.y, elbow.z
    ));

    // The residual rule still returns the same, now colliding, configuration...
    let old = evaluate(&blocked, IkChoice::Residual);
    assert_eq!(old.q, plain.q);
    assert!(
        old.verdicts.reachable && !old.verdicts.collision_free_env,
        "{old:?}"
    );
    assert_eq!(
        old.measures.as_ref().unwrap().env_obstacle.as_deref(),
        Some("post")
    );

    // ...while the clearance choice finds another converged start that misses the post.
    let new = evaluate(&blocked, IkChoice::default());
    assert!(new.verdicts.reachable, "{new:?}");
    assert!(new.verdicts.collision_free_env, "{new:?}");
    assert!(new.verdicts.feasible, "{new:?}");
    assert_ne!(new.q, plain.q);
    assert!(new.min_clearance() > 0.0 && old.min_clearance() < 0.0);
    assert!(new.reward > old.reward);
    // Deterministic: the same pose gives the same choice.
    assert_eq!(evaluate(&blocked, IkChoice::default()), new);
    // Trying every start can only raise the clearance of the chosen configuration.
    let all = evaluate(
        &blocked,
        IkChoice::Clearance {
            stop_margin: f64::INFINITY,
        },
    );
    assert!(all.verdicts.reachable && all.min_clearance() >= new.min_clearance());
}

#[test]
fn nan_stop_margin_is_rejected() {
    let opts = EvaluatorOptions {
        ik_choice: IkChoice::Clearance {
            stop_margin: f64::NAN,
        },
        ..Default::default()
    };
    let e = SingleArmEvaluator::new(builtin::panda(), &scene(""), ArmPlacement::Only, &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("stop_margin"), "{e}");
}
