//! Unit tests of the parent module.

use super::*;
use crate::refine::tests::{OBJ, grazing_scene, top_grasp};
use grasp_core::reward::DualPlacement;
use grasp_core::scene::builtin;

fn frame() -> ObjectFrame {
    ObjectFrame {
        centroid: Vector3::from(OBJ),
        kappa: 8.0,
    }
}

fn single_cost() -> SingleArmCost {
    let scene = grazing_scene(0.004);
    let ev = SingleArmEvaluator::new(
        grasp_core::robot::builtin::panda(),
        &scene,
        ArmPlacement::Only,
        &EvaluatorOptions::default(),
    )
    .unwrap();
    SingleArmCost::new(Arc::new(ev), frame(), GuidanceConfig::default()).unwrap()
}

#[test]
fn fd_gradient_matches_an_analytic_gradient() {
    let a = Vector3::new(0.3, -0.2, 0.5);
    let b = Vector3::new(0.2, 0.9, -0.4).normalize();
    // f(H) = ½‖t − a‖² + 1 − (R e_z)·b; body gradient [Rᵀ(t − a); −e_z × Rᵀ b].
    let f = |h: &SE3| {
        Some(
            0.5 * (h.translation - a).norm_squared() + 1.0
                - (h.rotation.to_matrix() * Vector3::z()).dot(&b),
        )
    };
    let pose = SE3::exp(&Vector6::new(0.1, 0.4, -0.2, 0.7, -0.3, 1.1));
    let r = pose.rotation.to_matrix();
    let rho = r.transpose() * (pose.translation - a);
    let phi = -Vector3::z().cross(&(r.transpose() * b));
    let analytic = Vector6::new(rho.x, rho.y, rho.z, phi.x, phi.y, phi.z);
    let fd = tangent_gradient(&pose, 1e-4, f).unwrap();
    assert!(
        (fd - analytic).norm() < 1e-6,
        "fd {fd:?} vs analytic {analytic:?}"
    );
    // And a wrong analytic gradient would be caught.
    assert!((fd + analytic).norm() > 0.1);
}

#[test]
fn the_guided_step_decreases_the_smooth_cost() {
    let cost = single_cost();
    let pose = top_grasp();
    let (f0, g) = cost.cost_and_gradient(&pose).unwrap();
    assert!(
        g.norm() > 1e-3,
        "a grazing grasp has a clearance gradient: {g:?}"
    );
    let v = cost.descent_move(&pose).unwrap();
    let moved = pose.compose(&SE3::exp(&v));
    let f1 = cost.local_cost(&pose, &moved).unwrap();
    assert!(f1 < f0, "{f0} -> {f1}");
    // The step chained into the chart moves the decoded pose downhill too.
    let mut state = GraspGenState {
        chart: frame().encode(&pose),
        pose,
    };
    cost.guide(
        &GraspGenState {
            chart: state.chart,
            pose,
        },
        &mut state,
    );
    let f2 = cost.local_cost(&pose, &state.pose).unwrap();
    assert!(f2 < f0, "{f0} -> {f2} through the chart");
    // Going the other way costs more: the sign of the gradient matters.
    let against = pose.compose(&SE3::exp(&-v));
    assert!(cost.local_cost(&pose, &against).unwrap() > f0);
}

#[test]
fn guidance_is_deterministic_and_skips_unusable_states() {
    let cost = single_cost();
    let pose = top_grasp();
    let s0 = GraspGenState {
        chart: frame().encode(&pose),
        pose,
    };
    let (mut a, mut b) = (s0, s0);
    cost.guide(&s0, &mut a);
    cost.guide(&s0, &mut b);
    assert_eq!(a.chart, b.chart);
    assert_ne!(a.chart, s0.chart);
    let nan = GraspGenState {
        chart: Vector6::from_element(f64::NAN),
        pose: SE3::from_translation(Vector3::from_element(f64::NAN)),
    };
    let mut c = s0;
    cost.guide(&nan, &mut c);
    assert_eq!(c.chart, s0.chart);
}

#[test]
fn dual_arm_step_decreases_the_joint_cost() {
    let scene = builtin::load("dual_arm_box").unwrap();
    let ev =
        DualArmEvaluator::from_scene(&scene, DualPlacement::Scene, &EvaluatorOptions::default())
            .unwrap();
    let pair: [SE3; 2] = std::array::from_fn(|k| {
        SE3::from_isometry(&ev.robot(k).fk_tool(ev.base(k), ev.robot(k).home()).unwrap())
    });
    let cost = DualArmCost::new(Arc::new(ev), GuidanceConfig::default()).unwrap();
    let (f0, g) = cost.cost_and_gradient(&pair).unwrap();
    assert!(g.iter().any(|x| x.abs() > 0.0));
    let v = cost.descent_move(&pair).unwrap();
    let moved: [SE3; 2] = std::array::from_fn(|p| {
        pair[p].compose(&SE3::exp(&Vector6::from_column_slice(&v[6 * p..6 * p + 6])))
    });
    let f1 = cost.local_cost(&pair, &moved).unwrap();
    assert!(f1 < f0, "{f0} -> {f1}");
    let (mut a, mut b) = (pair, pair);
    cost.guide(&pair, &mut a);
    cost.guide(&pair, &mut b);
    assert!((0..2).all(|p| a[p].translation == b[p].translation));
}

#[test]
fn bad_configs_name_the_field() {
    for (c, field) in [
        (
            GuidanceConfig {
                fd_step: 0.0,
                ..Default::default()
            },
            "fd_step",
        ),
        (
            GuidanceConfig {
                scale: -1.0,
                ..Default::default()
            },
            "scale",
        ),
        (
            GuidanceConfig {
                sharpness: f64::INFINITY,
                ..Default::default()
            },
            "sharpness",
        ),
        (
            GuidanceConfig {
                ik_candidates: 0,
                ..Default::default()
            },
            "ik_candidates",
        ),
    ] {
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
    assert!(
        GuidanceConfig {
            levels: Some(vec![3]),
            ..Default::default()
        }
        .acts_at(3)
    );
    assert!(
        !GuidanceConfig {
            levels: Some(vec![3]),
            ..Default::default()
        }
        .acts_at(2)
    );
}

#[test]
fn soft_min_bounds_the_minimum() {
    let ds = [0.05, 0.02, 0.3];
    let s = soft_min(ds.iter().copied(), 100.0);
    assert!(s <= 0.02 && s > 0.02 - (3.0f64).ln() / 100.0 - 1e-12, "{s}");
    assert!((softplus(1.0, 100.0) - 1.0).abs() < 1e-12 && softplus(-1.0, 100.0) < 1e-40);
}
