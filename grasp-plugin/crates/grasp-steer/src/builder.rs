//! The library API: `Steer2Grasp::single(scene)` / `Steer2Grasp::dual(scene)`, a few setters,
//! and `run(seed)`.

use grasp_core::reward::Judges;
use std::path::Path;
use std::time::Instant;

use manifolds::SE3;
use nalgebra::Point3;

use super::config::{MIN_CLOUD_POINTS, SteerConfig};
use super::error::SteerError;
use super::extra::{PairTerm, PoseTerm, validate_terms};
use super::method::Method;
use super::output::{Arm, RobotInfo, RunOutput, SCHEMA, SceneInfo, Summary, Timing};
use super::quality::DualQuality;
use super::sampling::StepHook;
use super::select::{population_warnings, ranked};
use super::single::{Generated, QualityTerm};
use super::{dual, single};
use grasp_core::grasp::dataset::pose_to_rows;
use grasp_core::reward::{
    ArmPlacement, CloudSource, DualArmEvaluator, DualPlacement, EvaluatorOptions,
    SingleArmEvaluator, resolve_cloud,
};
use grasp_core::robot::Gripper;
use grasp_core::scene::{PointCloud, RobotSource, Scene, builtin};
use grasp_priors::{
    ConditionedDiscriminator, DagDiffPrior, Discriminator, EpsNet, GraspGenPrior, ScoreNet, Weights,
};

/// Entry point of the library API.
///
/// ```
/// use grasp_steer::{Method, Steer2Grasp, SteerConfig};
/// let scene = grasp_core::scene::builtin::load("single_arm_shelf").unwrap();
/// let config = SteerConfig { n: 6, ..SteerConfig::single_arm() };
/// let out = Steer2Grasp::single(scene).method(Method::Fk).config(config).run(7).unwrap();
/// assert_eq!(out.grasps.len(), 6);
/// assert_eq!(out.grasps[0].rank, 1);
/// assert_eq!(out.config.seed, 7);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Steer2Grasp;

impl Steer2Grasp {
    /// A single-arm run in `scene` (one robot placement, or choose one with
    /// [`SingleArm::placement`]), with the single-arm defaults and FK steering.
    pub fn single(scene: Scene) -> SingleArm {
        SingleArm {
            common: Common::new(scene, SteerConfig::single_arm()),
            placement: ArmPlacement::Only,
            discriminator: Weights::Shipped,
            extra: Vec::new(),
        }
    }

    /// A dual-arm run in `scene` (exactly two robot placements), with the dual-arm defaults and
    /// FK steering.
    pub fn dual(scene: Scene) -> DualArm {
        DualArm {
            common: Common::new(scene, SteerConfig::dual_arm()),
            extra: Vec::new(),
        }
    }
}

/// A scene given by file path, or by built-in name when no such file exists. A `spec` that
/// looks like a path (it has a `/` or ends in `.toml` or `.json`) is always read as a file, so
/// a missing file is reported as such, not as an unknown built-in scene.
pub fn load_scene(spec: &str) -> Result<Scene, SteerError> {
    let path = Path::new(spec);
    if path.is_file() || looks_like_path(spec) {
        Ok(Scene::load(path)?)
    } else {
        Ok(builtin::load(spec)?)
    }
}

/// Whether a scene spec names a file rather than a built-in scene (built-in names are plain
/// identifiers such as `single_arm_shelf`).
fn looks_like_path(spec: &str) -> bool {
    let lower = spec.to_ascii_lowercase();
    spec.contains('/')
        || spec.contains(std::path::MAIN_SEPARATOR)
        || lower.ends_with(".toml")
        || lower.ends_with(".json")
}

/// Settings shared by both arms.
#[derive(Clone)]
struct Common {
    scene: Scene,
    prior: Weights,
    method: Method,
    config: SteerConfig,
    cloud: Option<Vec<[f64; 3]>>,
    hook: Option<StepHook>,
}

impl Common {
    fn new(scene: Scene, config: SteerConfig) -> Self {
        Common {
            scene,
            prior: Weights::Shipped,
            method: Method::Fk,
            config,
            cloud: None,
            hook: None,
        }
    }

    /// Evaluator options, with the object cloud checked.
    fn options(&self, config: &SteerConfig) -> Result<EvaluatorOptions, SteerError> {
        let cloud = match &self.cloud {
            Some(points) => {
                for (index, p) in points.iter().enumerate() {
                    if !p.iter().all(|v| v.is_finite()) {
                        return Err(SteerError::CloudNonFinite { index, value: *p });
                    }
                }
                if points.len() < MIN_CLOUD_POINTS {
                    return Err(SteerError::CloudTooSmall {
                        points: points.len(),
                        min: MIN_CLOUD_POINTS,
                    });
                }
                let pts = points
                    .iter()
                    .map(|p| Point3::new(p[0], p[1], p[2]))
                    .collect();
                CloudSource::Given(
                    PointCloud::new(pts, None)
                        .map_err(|e| SteerError::config("cloud", "a usable point cloud", e))?,
                )
            }
            None => CloudSource::SceneOrSampled {
                points: config.cloud_points,
            },
        };
        Ok(EvaluatorOptions {
            reward: config.reward,
            seed: config.seed,
            cloud,
            ..EvaluatorOptions::default()
        })
    }

    /// The run's configuration (seeded) and evaluator options, after the checks every run
    /// makes first: at least one particle, well-formed user terms, a usable cloud.
    fn prepare<G>(
        &self,
        seed: u64,
        extra: &[super::extra::ExtraTerm<G>],
    ) -> Result<(SteerConfig, EvaluatorOptions), SteerError> {
        let config = SteerConfig {
            seed,
            ..self.config.clone()
        };
        if config.n == 0 {
            return Err(SteerError::config("n", "at least 1", 0));
        }
        validate_terms(extra)?;
        let options = self.options(&config)?;
        Ok((config, options))
    }

    /// The cloud the evaluator uses, as the networks' `f32` input.
    fn network_cloud(&self, options: &EvaluatorOptions) -> Result<Vec<[f32; 3]>, SteerError> {
        let cloud = resolve_cloud(&self.scene, options)?;
        if cloud.len() < MIN_CLOUD_POINTS {
            return Err(SteerError::CloudTooSmall {
                points: cloud.len(),
                min: MIN_CLOUD_POINTS,
            });
        }
        Ok(cloud
            .points()
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect())
    }

    fn robot_info(&self, indices: &[usize], judges: &[Judges]) -> Vec<RobotInfo> {
        indices
            .iter()
            .filter_map(|&i| self.scene.robots().get(i))
            .zip(judges)
            .map(|(r, j)| RobotInfo {
                name: r.name.clone(),
                model: match &r.source {
                    RobotSource::Model(m) => m.clone(),
                    RobotSource::Urdf(p) => p.display().to_string(),
                },
                base: pose_to_rows(&r.base),
                judges: Some(*j),
            })
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        arm: Arm,
        config: SteerConfig,
        robots: Vec<RobotInfo>,
        generated: Generated,
        quality: Vec<Option<f64>>,
        mut warnings: Vec<String>,
        mut timing: Timing,
        start: Instant,
    ) -> RunOutput {
        let Generated {
            candidates,
            diagnostics,
            sampled,
            bad_extra,
            ..
        } = generated;
        let grasps = ranked(candidates, quality);
        warnings.extend(population_warnings(
            self.method,
            &grasps,
            sampled,
            bad_extra,
        ));
        timing.total_ms = ms(start);
        RunOutput {
            schema: SCHEMA.to_string(),
            scene: SceneInfo {
                name: self
                    .scene
                    .spec()
                    .name
                    .clone()
                    .unwrap_or_else(|| "unnamed".into()),
                robots,
            },
            arm,
            method: self.method,
            prior: match &self.prior {
                Weights::Shipped => "shipped".into(),
                Weights::File(p) => p.display().to_string(),
                Weights::Foreign { path, .. } => path.display().to_string(),
            },
            requested: config.n,
            config,
            sampled,
            summary: Summary::of(&grasps),
            grasps,
            diagnostics,
            warnings,
            timing: Some(timing),
        }
    }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

macro_rules! common_setters {
    () => {
        /// Where the prior's weights come from (default: shipped).
        pub fn prior(mut self, weights: Weights) -> Self {
            self.common.prior = weights;
            self
        }
        /// The generation method (default: [`Method::Fk`]).
        pub fn method(mut self, method: Method) -> Self {
            self.common.method = method;
            self
        }
        /// The whole configuration (its `seed` is replaced by the one given to `run`).
        pub fn config(mut self, config: SteerConfig) -> Self {
            self.common.config = config;
            self
        }
        /// An observed object cloud (world frame, metres) instead of the scene's or a sampled one.
        pub fn cloud(mut self, points: Vec<[f64; 3]>) -> Self {
            self.common.cloud = Some(points);
            self
        }
        /// A hook called after every reverse step with `(done, total)`, e.g. for a progress bar.
        pub fn on_step(mut self, hook: StepHook) -> Self {
            self.common.hook = Some(hook);
            self
        }
        /// The configuration as it stands.
        pub fn current_config(&self) -> &SteerConfig {
            &self.common.config
        }
    };
}

/// A single-arm run being configured; see [`Steer2Grasp`].
#[derive(Clone)]
pub struct SingleArm {
    common: Common,
    placement: ArmPlacement,
    discriminator: Weights,
    extra: Vec<PoseTerm>,
}

impl SingleArm {
    common_setters!();

    /// Which scene placement is the arm (default: the scene's only one).
    pub fn placement(mut self, placement: ArmPlacement) -> Self {
        self.placement = placement;
        self
    }

    /// Where the discriminator that ranks the grasps comes from (default: shipped).
    pub fn discriminator(mut self, weights: Weights) -> Self {
        self.discriminator = weights;
        self
    }

    /// Adds a user term `weight · clamp(score(pose), −1, 1)` to the reward (see [`PoseTerm`]).
    pub fn reward_term(
        mut self,
        name: &str,
        weight: f64,
        score: impl Fn(&nalgebra::Isometry3<f64>) -> f64 + Send + Sync + 'static,
    ) -> Self {
        self.extra.push(PoseTerm::new(name, weight, score));
        self
    }

    /// Runs with `seed`; the same seed gives the same output (apart from `timing`).
    pub fn run(&self, seed: u64) -> Result<RunOutput, SteerError> {
        let start = Instant::now();
        let c = &self.common;
        let (config, options) = c.prepare(seed, &self.extra)?;
        let evaluator = std::sync::Arc::new(SingleArmEvaluator::from_scene(
            &c.scene,
            self.placement,
            &options,
        )?);
        let cloud = c.network_cloud(&options)?;
        let (net, net_config) = c.prior.load::<EpsNet>()?;
        let prior = GraspGenPrior::new(&net, &net_config, &cloud)?;
        config.validate_for(c.method, smc_core::Prior::num_steps(&prior))?;
        // The discriminator always ranks the grasps at the end; it joins the steering reward
        // only when asked for, and is then loaded and conditioned once for both.
        let condition = || -> Result<ConditionedDiscriminator, SteerError> {
            let (disc, disc_config) = self.discriminator.load::<Discriminator>()?;
            Ok(ConditionedDiscriminator::new(&disc, &disc_config, &cloud)?)
        };
        let scorer = if config.quality_weight > 0.0 {
            Some(condition()?)
        } else {
            None
        };
        let mut timing = Timing {
            setup_ms: ms(start),
            ..Timing::default()
        };

        let t = Instant::now();
        let generated = single::generate(
            &prior,
            &evaluator,
            &self.extra,
            scorer.as_ref().map(|d| QualityTerm {
                weight: config.quality_weight,
                discriminator: d,
            }),
            c.method,
            &config,
            c.hook.as_ref(),
        )?;
        timing.evaluation_ms = generated.evaluation_ms;
        timing.sampling_ms = (ms(t) - generated.evaluation_ms).max(0.0);

        let t = Instant::now();
        let scorer = match scorer {
            Some(scorer) => scorer,
            None => condition()?,
        };
        let poses: Vec<SE3> = generated
            .candidates
            .iter()
            .map(|g| SE3::from_isometry(&g.poses[0]))
            .collect();
        let quality = scorer.confidence(&poses).into_iter().map(Some).collect();
        timing.quality_ms = ms(t);

        let robots = c.robot_info(
            &evaluator.placement().into_iter().collect::<Vec<_>>(),
            &[evaluator.judges()],
        );
        Ok(c.finish(
            Arm::Single,
            config,
            robots,
            generated,
            quality,
            Vec::new(),
            timing,
            start,
        ))
    }
}

/// A dual-arm run being configured; see [`Steer2Grasp`].
#[derive(Clone)]
pub struct DualArm {
    common: Common,
    extra: Vec<PairTerm>,
}

impl DualArm {
    common_setters!();

    /// Adds a user term on the pose pair (see [`PairTerm`]).
    pub fn reward_term(
        mut self,
        name: &str,
        weight: f64,
        score: impl Fn(&[nalgebra::Isometry3<f64>; 2]) -> f64 + Send + Sync + 'static,
    ) -> Self {
        self.extra.push(PairTerm::new(name, weight, score));
        self
    }

    /// Runs with `seed`; the same seed gives the same output (apart from `timing`).
    pub fn run(&self, seed: u64) -> Result<RunOutput, SteerError> {
        let start = Instant::now();
        let c = &self.common;
        let (config, options) = c.prepare(seed, &self.extra)?;
        let evaluator = std::sync::Arc::new(DualArmEvaluator::from_scene(
            &c.scene,
            DualPlacement::Scene,
            &options,
        )?);
        let cloud = c.network_cloud(&options)?;
        let (net, net_config) = c.prior.load::<ScoreNet>()?;
        let prior = DagDiffPrior::new(&net, &net_config, &cloud)?;
        config.validate_for(c.method, smc_core::Prior::num_steps(&prior))?;
        if config.quality_weight != 0.0 {
            return Err(SteerError::config(
                "quality_weight",
                "0 for two arms (the dual-arm reward has no quality term)",
                config.quality_weight,
            ));
        }
        let mut timing = Timing {
            setup_ms: ms(start),
            ..Timing::default()
        };

        let t = Instant::now();
        let generated = dual::generate(
            &prior,
            &evaluator,
            &self.extra,
            c.method,
            &config,
            c.hook.as_ref(),
        )?;
        timing.evaluation_ms = generated.evaluation_ms;
        timing.sampling_ms = (ms(t) - generated.evaluation_ms).max(0.0);

        let t = Instant::now();
        let mut warnings = Vec::new();
        let gripper = evaluator
            .robot(0)
            .gripper()
            .cloned()
            .unwrap_or_else(Gripper::franka_hand);
        let quality = match DualQuality::for_scene(&c.scene, gripper) {
            Ok(q) => {
                let pairs: Vec<_> = generated
                    .candidates
                    .iter()
                    .map(|g| [g.poses[0], g.poses[1]])
                    .collect();
                q.scores(&pairs).into_iter().map(Some).collect()
            }
            Err(e) => {
                warnings.push(format!("no dual force-closure quality: {e}"));
                vec![None; generated.candidates.len()]
            }
        };
        timing.quality_ms = ms(t);

        let robots = c.robot_info(&[0, 1], &evaluator.judges());
        Ok(c.finish(
            Arm::Dual,
            config,
            robots,
            generated,
            quality,
            warnings,
            timing,
            start,
        ))
    }
}

#[cfg(test)]
mod tests {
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
}
