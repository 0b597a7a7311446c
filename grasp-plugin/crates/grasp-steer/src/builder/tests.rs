//! Tests of the builder: shapes, determinism, the checks every run makes, both arms.

use super::*;

fn shelf() -> Scene {
    builtin::load("single_arm_shelf").unwrap()
}

fn small(n: usize) -> SteerConfig {
    SteerConfig {
        n,
        ..SteerConfig::single_arm()
    }
}

#[test]
fn same_seed_same_bytes_and_shapes() {
    let run = Steer2Grasp::single(shelf())
        .method(Method::Fk)
        .config(small(10));
    let a = run.run(3).unwrap();
    let b = run.run(3).unwrap();
    assert_eq!(a.to_json(false), b.to_json(false));
    assert_ne!(a.to_json(false), run.run(4).unwrap().to_json(false));
    assert_eq!(a.grasps.len(), 10);
    assert_eq!(a.diagnostics.steps.len(), 10);
    for (i, g) in a.grasps.iter().enumerate() {
        assert_eq!(g.rank, i + 1);
        assert_eq!(
            (g.poses.len(), g.joints.len(), g.reward.arms.len()),
            (1, 1, 1)
        );
        assert_eq!(g.joints[0].len(), 7, "a Panda configuration");
        let q = g.quality.unwrap();
        assert!((0.0..=1.0).contains(&q));
    }
    assert!(a.grasps.windows(2).all(|w| w[0].quality >= w[1].quality));
    let back: RunOutput = serde_json::from_str(&a.to_json(true)).unwrap();
    assert_eq!(back.grasps, a.grasps);
    // Every stage is timed, and the stages fit inside the total.
    let t = a.timing.as_ref().unwrap();
    assert!(
        t.setup_ms > 0.0 && t.sampling_ms > 0.0 && t.evaluation_ms > 0.0 && t.quality_ms > 0.0,
        "{t:?}"
    );
    assert!(
        t.setup_ms + t.sampling_ms + t.evaluation_ms + t.quality_ms <= t.total_ms + 1e-6,
        "{t:?}"
    );
}

#[test]
fn zero_particles_is_an_error_naming_n() {
    let e = Steer2Grasp::single(shelf())
        .config(small(0))
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("n must be at least 1"), "{e}");
}

#[test]
fn bad_clouds_are_refused_by_index_and_count() {
    let mut pts: Vec<[f64; 3]> = (0..64)
        .map(|i| [0.7, 0.05, 0.7 + 0.001 * i as f64])
        .collect();
    pts[5][1] = f64::NAN;
    let e = Steer2Grasp::single(shelf())
        .config(small(4))
        .cloud(pts)
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("point 5"), "{e}");
    let few = vec![[0.7, 0.05, 0.77]; 3];
    let e = Steer2Grasp::single(shelf())
        .config(small(4))
        .cloud(few)
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("3 point(s)") && e.contains(&MIN_CLOUD_POINTS.to_string()),
        "{e}"
    );
}

#[test]
fn unknown_builtin_lists_the_known_ones() {
    let e = load_scene("no_such_scene").unwrap_err().to_string();
    assert!(
        e.contains("no_such_scene") && e.contains("single_arm_shelf"),
        "{e}"
    );
}

#[test]
fn a_missing_scene_file_is_reported_as_a_missing_file() {
    for spec in [
        "/x/nonexistent.toml",
        "scenes/nonexistent.json",
        "nonexistent.TOML",
    ] {
        let e = load_scene(spec).unwrap_err().to_string();
        assert!(
            e.contains(spec) && e.contains("cannot read scene file") && !e.contains("built-in"),
            "{e}"
        );
    }
    // A path with another extension says so rather than looking up a built-in.
    let e = load_scene("/x/scene.yaml").unwrap_err().to_string();
    assert!(e.contains("unsupported scene file extension"), "{e}");
}

#[test]
fn oversample_m_below_n_stops_only_the_oversample_method() {
    let config = SteerConfig {
        n: 4,
        oversample_m: 2,
        ..SteerConfig::single_arm()
    };
    let run = Steer2Grasp::single(shelf()).config(config);
    let out = run.clone().method(Method::Plain).run(0).unwrap();
    assert_eq!(out.grasps.len(), 4);
    let e = run
        .method(Method::Oversample)
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("oversample_m must be at least n = 4"), "{e}");
}

#[test]
fn the_other_priors_weight_file_is_refused_by_name() {
    use grasp_priors::Shipped;
    let dir = std::env::temp_dir().join(format!("steer-weights-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("dual.json"), ScoreNet::SHIPPED_META).unwrap();
    std::fs::write(dir.join("dual.bpk"), ScoreNet::SHIPPED_WEIGHTS).unwrap();
    let e = Steer2Grasp::single(shelf())
        .prior(Weights::File(dir.join("dual")))
        .config(small(4))
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("dual") && e.contains("DAGDiff"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unreachable_scene_still_gives_n_honest_grasps_and_a_warning() {
    // The robot stands 20 m away from the shelf.
    let far = ArmPlacement::Base(nalgebra::Isometry3::translation(20.0, 0.0, 0.0));
    let mut run = Steer2Grasp::single(shelf())
        .method(Method::Fk)
        .config(small(8));
    run = run.placement(far);
    // An explicit base names no robot model for `from_scene`: that is a clear error too.
    let e = run.run(0).unwrap_err().to_string();
    assert!(e.contains("explicit base"), "{e}");
    let original = builtin::source("single_arm_shelf").unwrap();
    let text = original.replace(
        "base = { xyz = [0.0, 0.0, 0.0] }",
        "base = { xyz = [20.0, 0.0, 0.0] }",
    );
    assert_ne!(text, original, "the test must move the robot's base");
    let scene = Scene::from_toml_str(&text, "far", None).unwrap();
    let out = Steer2Grasp::single(scene)
        .method(Method::Fk)
        .config(small(8))
        .run(0)
        .unwrap();
    assert_eq!(out.grasps.len(), 8);
    assert!(
        out.grasps
            .iter()
            .all(|g| !g.verdicts.reachable && !g.verdicts.feasible)
    );
    assert!(
        out.warnings.iter().any(|w| w.contains("reachable")),
        "{:?}",
        out.warnings
    );
}

#[test]
fn rejection_keeps_at_most_n_feasible_grasps() {
    let out = Steer2Grasp::single(shelf())
        .method(Method::Rejection)
        .config(small(12))
        .run(1)
        .unwrap();
    assert!(out.grasps.len() <= 12 && out.sampled == 12);
    assert!(out.grasps.iter().all(|g| g.verdicts.feasible));
}

#[test]
fn a_quality_weight_is_refused_for_two_arms_and_checked_for_one() {
    let config = SteerConfig {
        n: 4,
        oversample_m: 4,
        quality_weight: 1.0,
        ..SteerConfig::dual_arm()
    };
    let err = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
        .config(config)
        .run(0)
        .unwrap_err()
        .to_string();
    assert!(err.contains("quality_weight"), "{err}");
    let bad = SteerConfig {
        quality_weight: f64::NAN,
        ..SteerConfig::single_arm()
    };
    let err = bad.validate(10).unwrap_err().to_string();
    assert!(err.contains("quality_weight"), "{err}");
}

#[test]
fn a_quality_weight_steers_towards_confident_grasps() {
    // The same seeded runs with and without the term, on a shipped scene: with a large
    // weight the returned grasps are the discriminator's more confident ones (its ranking
    // score). One run is a noisy witness (resampling on a dominant term can collapse onto
    // one ancestor), so four seeds are pooled. The term's clearest effect is on the tail:
    // it removes the grasps the discriminator distrusts.
    let run = |quality_weight, seed| {
        let config = SteerConfig {
            quality_weight,
            ..SteerConfig::single_arm()
        };
        let out = Steer2Grasp::single(builtin::load("single_arm_shelf").unwrap())
            .method(Method::Fk)
            .config(config)
            .run(seed)
            .unwrap();
        let confidences: Vec<f64> = out.grasps.iter().map(|g| g.quality.unwrap()).collect();
        let mean = confidences.iter().sum::<f64>() / confidences.len() as f64;
        let least = confidences.iter().copied().fold(1.0, f64::min);
        (mean, least)
    };
    const SEEDS: u64 = 4;
    let pooled = |quality_weight| {
        let runs: Vec<(f64, f64)> = (0..SEEDS).map(|seed| run(quality_weight, seed)).collect();
        let mean = runs.iter().map(|r| r.0).sum::<f64>() / SEEDS as f64;
        let least_shortfall = runs.iter().map(|r| 1.0 - r.1).sum::<f64>() / SEEDS as f64;
        (mean, least_shortfall)
    };
    let ((mean_without, tail_without), (mean_with, tail_with)) = (pooled(0.0), pooled(4.0));
    // Measured with the shipped weights: mean 0.939 → 0.972, and the least confident
    // grasp's shortfall from 1 falls from 0.56 to 0.10 (every seed at least halves it).
    assert!(
        mean_with > mean_without,
        "mean confidence {mean_without} → {mean_with}"
    );
    assert!(
        tail_with < 0.5 * tail_without,
        "shortfall of the least confident grasp {tail_without} → {tail_with}"
    );
}

#[test]
fn dual_runs_have_two_poses_two_configurations_and_a_quality() {
    let config = SteerConfig {
        n: 6,
        oversample_m: 6,
        ..SteerConfig::dual_arm()
    };
    let out = Steer2Grasp::dual(builtin::load("dual_arm_box").unwrap())
        .config(config)
        .run(0)
        .unwrap();
    assert_eq!(out.grasps.len(), 6);
    assert_eq!(out.scene.robots.len(), 2);
    for g in &out.grasps {
        assert_eq!((g.poses.len(), g.joints.len()), (2, 2));
        assert!(g.reward.inter.is_some() && g.verdicts.collision_free_inter.is_some());
        assert!(g.quality.is_some_and(|q| q >= 0.0));
    }
    assert_eq!(out.diagnostics.steps.len(), 225);
}

#[test]
fn prior_after_custom_prior_goes_back_to_the_weights() {
    struct Zero;
    impl EpsModel for Zero {
        fn name(&self) -> String {
            "zero".into()
        }
        fn schedule(&self) -> grasp_priors::config::DdpmScheduleConfig {
            Default::default()
        }
        fn kappa(&self) -> f64 {
            5.0
        }
        fn eps(
            &self,
            _: usize,
            x: &[[f64; 6]],
            _: &custom::ObjectCondition,
        ) -> Result<Vec<[f64; 6]>, String> {
            Ok(vec![[0.0; 6]; x.len()])
        }
    }
    let run = Steer2Grasp::single(shelf())
        .method(Method::Plain)
        .config(small(2))
        .custom_prior(Arc::new(Zero));
    assert_eq!(run.run(0).unwrap().prior, PriorRecord::custom("zero"));
    let back = run.prior(Weights::Shipped).run(0).unwrap();
    assert_eq!(back.prior, PriorRecord::from("shipped"));
}
