//! Analytic user models (the exact denoisers of a few grasps) steered by FK on built-in scenes:
//! finite, valid grasps, and a run record that names the model.

use std::sync::Arc;

use grasp_core::scene::builtin;
use grasp_steer::custom::SE3;
use grasp_steer::{Method, PriorRecord, Steer2Grasp, SteerConfig};

use super::models::{FewGrasps, FewPairs};

/// A record's 4×4 row-major pose as an [`SE3`].
fn pose(rows: &[[f64; 4]; 4]) -> SE3 {
    SE3::from_isometry(&grasp_core::grasp::dataset::rows_to_pose(rows).unwrap())
}

fn is_rigid(rows: &[[f64; 4]; 4]) -> bool {
    let r = |i: usize, j: usize| rows[i][j];
    let orthonormal = (0..3).all(|i| {
        (0..3).all(|j| {
            let dot: f64 = (0..3).map(|k| r(i, k) * r(j, k)).sum();
            (dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-6
        })
    });
    orthonormal && rows.iter().flatten().all(|v| v.is_finite()) && rows[3] == [0.0, 0.0, 0.0, 1.0]
}

#[test]
fn fk_on_the_exact_eps_of_a_few_grasps_gives_valid_grasps_named_by_the_model() {
    // The data: the feasible grasps of a shipped plain run on the same scene.
    let scene = || builtin::load("single_arm_shelf").unwrap();
    let small = SteerConfig {
        n: 24,
        ..SteerConfig::single_arm()
    };
    let seed_run = Steer2Grasp::single(scene())
        .method(Method::Rejection)
        .config(small.clone())
        .run(0)
        .unwrap();
    let grasps: Vec<SE3> = seed_run
        .grasps
        .iter()
        .map(|g| pose(&g.poses[0]))
        .take(5)
        .collect();
    assert!(
        !grasps.is_empty(),
        "the shipped prior found no feasible grasp"
    );

    let n_data = grasps.len();
    let out = Steer2Grasp::single(scene())
        .custom_prior(Arc::new(FewGrasps { grasps }))
        .method(Method::Fk)
        .config(SteerConfig {
            n: 12,
            ..SteerConfig::single_arm()
        })
        .run(1)
        .unwrap();
    assert_eq!(out.grasps.len(), 12);
    assert_eq!(
        out.prior,
        PriorRecord::custom(format!("exact-eps-of-{n_data}-grasps"))
    );
    assert!(out.to_json(false).contains(r#""kind": "custom""#));
    for g in &out.grasps {
        assert!(is_rigid(&g.poses[0]), "{:?}", g.poses[0]);
        assert!(g.reward.total.is_finite() && g.quality.is_some_and(f64::is_finite));
    }
    // Samples of an exact denoiser land near its (feasible) data.
    assert!(
        out.grasps.iter().filter(|g| g.verdicts.feasible).count() >= 6,
        "{:?}",
        out.summary
    );
}

#[test]
fn fk_on_the_exact_score_of_a_few_pairs_gives_valid_pairs_named_by_the_model() {
    let scene = || builtin::load("dual_arm_box").unwrap();
    let config = SteerConfig {
        n: 4,
        oversample_m: 4,
        ..SteerConfig::dual_arm()
    };
    let seed_run = Steer2Grasp::dual(scene())
        .method(Method::Plain)
        .config(config.clone())
        .run(0)
        .unwrap();
    let pairs: Vec<[SE3; 2]> = seed_run
        .grasps
        .iter()
        .map(|g| [pose(&g.poses[0]), pose(&g.poses[1])])
        .collect();
    let out = Steer2Grasp::dual(scene())
        .custom_prior(Arc::new(FewPairs { pairs }))
        .method(Method::Fk)
        .config(config)
        .run(1)
        .unwrap();
    assert_eq!(out.grasps.len(), 4);
    assert_eq!(out.prior, PriorRecord::custom("exact-score-of-4-pairs"));
    for g in &out.grasps {
        assert!(g.poses.iter().all(is_rigid), "{:?}", g.poses);
        assert!(g.reward.total.is_finite());
    }
}
